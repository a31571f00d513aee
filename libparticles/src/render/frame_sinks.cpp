// Frame sinks (particles/render.hpp): an ffmpeg pipe for MP4 and a PNG sequence.
//
// Threading: write() runs on the caller's thread and only copies the frame into a queue of
// kQueueDepth buffers; one worker thread per sink encodes (PNG) or pushes the bytes into ffmpeg's
// stdin, so encoding overlaps with simulating and drawing the next frame. The worker never
// throws across the thread: it records the first error, and the caller's next write() or
// finish() turns it into an IoError (with ffmpeg's own message when ffmpeg is why).
//
// Files: nothing exists under the final name before finish(). ffmpeg writes a hidden temporary
// file beside it (renamed when ffmpeg exits with status 0); PNG frames appear whole, one by one.
//
// ffmpeg runs in its own process group, so a Ctrl-C at the terminal reaches only `particles`,
// which then closes the pipe and lets ffmpeg end the file properly. SIGPIPE (ffmpeg gone) is
// blocked in the worker thread: write() then fails with EPIPE and the error is reported instead
// of the signal killing the process.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "particles/errors.hpp"
#include "particles/render.hpp"
#include "render/output_file.hpp"

extern char** environ;

namespace particles {
namespace {

constexpr std::size_t kQueueDepth = 2;

/// The worker-thread half shared by both sinks.
class AsyncSink : public FrameSink {
public:
    ~AsyncSink() override = default;

    void write(const Image& frame) final {
        const auto t0 = std::chrono::steady_clock::now();
        std::unique_lock lock(m_mutex);
        m_changed.wait(lock, [&] { return m_queue.size() < kQueueDepth || m_error; });
        m_wait += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (m_error) {
            lock.unlock();
            fail();
        }
        Image buffer;
        if (!m_free.empty()) {
            buffer = std::move(m_free.back());
            m_free.pop_back();
        }
        buffer.width = frame.width;
        buffer.height = frame.height;
        buffer.rgba.assign(frame.rgba.begin(), frame.rgba.end());
        m_queue.push_back(std::move(buffer));
        m_changed.notify_all();
    }

    void finish() final {
        stopWorker();
        if (m_error) fail();
        try {
            commit();
        } catch (...) {
            discard();
            throw;
        }
        m_done = true;
    }

    void abort() noexcept final {
        {
            std::lock_guard lock(m_mutex);
            m_aborting = true;
        }
        stopWorker();
        if (!m_done) discard();
        m_done = true;
    }

    std::int64_t framesWritten() const final {
        std::lock_guard lock(m_mutex);
        return m_written;
    }
    double waitSeconds() const final { return m_wait; }

protected:
    /// Encodes or sends one frame; runs on the worker thread; throws IoError.
    virtual void consume(const Image& frame, std::int64_t index) = 0;
    /// On the caller's thread once every frame is consumed: close, check, rename.
    virtual void commit() = 0;
    /// Removes what must not stay (temporary files, a child process); never throws.
    virtual void discard() noexcept = 0;
    /// The message for a failure recorded by the worker (the video sink asks ffmpeg why).
    virtual std::string explain(const std::string& worker_error) { return worker_error; }
    /// Runs first on the worker thread.
    virtual void onWorkerStart() {}

    void startWorker() { m_worker = std::thread([this] { work(); }); }
    /// Call from the destructor of the most derived class: the worker uses its virtuals.
    void shutDown() noexcept {
        if (!m_done) abort();
    }

private:
    void work() {
        onWorkerStart();
        for (;;) {
            Image frame;
            std::int64_t index = 0;
            {
                std::unique_lock lock(m_mutex);
                m_changed.wait(lock, [&] { return !m_queue.empty() || m_closing || m_aborting; });
                if (m_aborting || m_queue.empty()) return;
                frame = std::move(m_queue.front());
                m_queue.pop_front();
                index = m_written;
            }
            std::optional<std::string> error;
            try {
                consume(frame, index);
            } catch (const std::exception& e) {
                error = e.what();
            }
            std::lock_guard lock(m_mutex);
            m_free.push_back(std::move(frame));
            if (error) {
                m_error = std::move(error);
                m_queue.clear();
                m_changed.notify_all();
                return;
            }
            ++m_written;
            m_changed.notify_all();
        }
    }

    void stopWorker() noexcept {
        {
            std::lock_guard lock(m_mutex);
            m_closing = true;
        }
        m_changed.notify_all();
        if (m_worker.joinable()) m_worker.join();
    }

    [[noreturn]] void fail() {
        stopWorker();
        std::string message;
        try {
            message = explain(*m_error);
        } catch (...) {
            message = *m_error;
        }
        discard();
        m_done = true;
        throw IoError(message);
    }

    mutable std::mutex m_mutex;
    std::condition_variable m_changed;
    std::deque<Image> m_queue;
    std::vector<Image> m_free;
    std::optional<std::string> m_error;
    bool m_closing = false, m_aborting = false, m_done = false;
    std::int64_t m_written = 0;
    double m_wait = 0.0;
    std::thread m_worker;
};

// --- PNG sequence ------------------------------------------------------------------------------

class PngSequenceSink final : public AsyncSink {
public:
    PngSequenceSink(std::string directory, int level) : m_directory(std::move(directory)), m_level(level) {
        std::error_code ec;
        std::filesystem::create_directories(m_directory, ec);
        if (ec || !std::filesystem::is_directory(m_directory))
            throw IoError("cannot make the folder '" + m_directory + "': " + (ec ? ec.message() : "not a folder"));
        if (::access(m_directory.c_str(), W_OK) != 0)
            throw IoError("cannot write into '" + m_directory + "': " + std::strerror(errno));
        startWorker();
    }
    ~PngSequenceSink() override { shutDown(); }

private:
    void consume(const Image& frame, std::int64_t index) override {
        writePng((std::filesystem::path(m_directory) / pngSequenceName(index)).string(), frame, m_level);
    }
    void commit() override {}
    void discard() noexcept override {} // every file written is whole; an unfinished one is gone

    std::string m_directory;
    int m_level;
};

// --- ffmpeg ------------------------------------------------------------------------------------

std::string tail(FILE* file, std::size_t max_bytes) {
    if (file == nullptr) return {};
    std::fflush(file);
    std::fseek(file, 0, SEEK_END);
    const long size = std::ftell(file);
    const long from = size > static_cast<long>(max_bytes) ? size - static_cast<long>(max_bytes) : 0;
    std::fseek(file, from, SEEK_SET);
    std::string text(static_cast<std::size_t>(size - from), '\0');
    text.resize(std::fread(text.data(), 1, text.size(), file));
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
    // Keep the last three lines: ffmpeg's final words name the cause.
    std::size_t cut = text.size();
    for (int lines = 0; lines < 3 && cut != std::string::npos && cut > 0; ++lines) cut = text.rfind('\n', cut - 1);
    if (cut != std::string::npos && cut < text.size()) text = text.substr(cut + 1);
    for (char& c : text)
        if (c == '\n') c = ';';
    return text;
}

class VideoSink final : public AsyncSink {
public:
    explicit VideoSink(const VideoOptions& o)
        : m_options(o), m_temporary(detail::temporaryPathFor(o.path)),
          m_folder(std::filesystem::path(o.path).parent_path().empty() ? "." : std::filesystem::path(o.path).parent_path().string()) {
        const std::string program = findProgram(o.ffmpeg);
        if (program.empty())
            throw IoError(o.ffmpeg + " not found on PATH (it encodes '" + o.path +
                          "'): install it (Debian: apt-get install ffmpeg), or write PNG frames with -o DIR/");
        m_stderr = std::tmpfile();
        if (m_stderr == nullptr) throw IoError(std::string("cannot make a temporary file for ffmpeg's messages: ") + std::strerror(errno));

        int fds[2];
        if (::pipe2(fds, O_CLOEXEC) != 0) {
            std::fclose(m_stderr);
            throw IoError(std::string("cannot make a pipe to ffmpeg: ") + std::strerror(errno));
        }
        m_pipe = fds[1];
        // A deeper pipe means fewer round trips per frame (a 1080p frame is 8 MB); best effort.
        ::fcntl(m_pipe, F_SETPIPE_SZ, 1 << 20);

        char size[32], fps[32], crf[16];
        std::snprintf(size, sizeof size, "%dx%d", o.width, o.height);
        std::snprintf(fps, sizeof fps, "%.9g", o.fps);
        std::snprintf(crf, sizeof crf, "%d", o.crf);
        const std::vector<std::string> args = {
            program, "-hide_banner", "-loglevel", "error", "-nostats",
            "-f", "rawvideo", "-pixel_format", "rgba", "-video_size", size, "-framerate", fps, "-i", "pipe:0",
            "-an", "-c:v", "libx264", "-preset", o.preset, "-crf", crf, "-pix_fmt", "yuv420p",
            "-movflags", "+faststart", "-f", "mp4", "-y", m_temporary};
        std::vector<char*> argv;
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);

        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
        posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
        posix_spawn_file_actions_adddup2(&actions, fileno(m_stderr), STDERR_FILENO);
        posix_spawnattr_t attributes;
        posix_spawnattr_init(&attributes);
        sigset_t none, defaults;
        sigemptyset(&none);
        sigemptyset(&defaults);
        for (int s : {SIGPIPE, SIGINT, SIGTERM}) sigaddset(&defaults, s);
        posix_spawnattr_setsigmask(&attributes, &none);
        posix_spawnattr_setsigdefault(&attributes, &defaults);
        posix_spawnattr_setpgroup(&attributes, 0);
        posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
        const int status = ::posix_spawn(&m_pid, program.c_str(), &actions, &attributes, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        posix_spawnattr_destroy(&attributes);
        ::close(fds[0]);
        if (status != 0) {
            ::close(m_pipe);
            std::fclose(m_stderr);
            m_pid = -1;
            throw IoError("cannot start " + program + ": " + std::strerror(status));
        }
        startWorker();
    }

    ~VideoSink() override {
        shutDown();
        if (m_stderr != nullptr) std::fclose(m_stderr);
    }

private:
    void onWorkerStart() override {
        sigset_t pipe_signal;
        sigemptyset(&pipe_signal);
        sigaddset(&pipe_signal, SIGPIPE);
        pthread_sigmask(SIG_BLOCK, &pipe_signal, nullptr);
    }

    void consume(const Image& frame, std::int64_t) override {
        // ffmpeg goes on writing into a removed folder (an unlinked file) to the end of a long
        // render, which then cannot be renamed: stop at the next frame instead (issue 18).
        struct stat folder {};
        if (::stat(m_folder.c_str(), &folder) != 0)
            throw IoError("cannot write '" + m_options.path + "': its folder '" + m_folder + "' is gone (" +
                          std::strerror(errno) + ")");
        const char* p = reinterpret_cast<const char*>(frame.rgba.data());
        std::size_t left = frame.rgba.size();
        while (left > 0) {
            const ssize_t n = ::write(m_pipe, p, left);
            if (n < 0) {
                if (errno == EINTR) continue;
                const int error = errno;
                if (error == EPIPE) {
                    // Swallow the SIGPIPE this write raised (blocked in this thread).
                    sigset_t pipe_signal;
                    sigemptyset(&pipe_signal);
                    sigaddset(&pipe_signal, SIGPIPE);
                    const timespec zero{0, 0};
                    sigtimedwait(&pipe_signal, nullptr, &zero);
                }
                throw IoError("ffmpeg stopped reading frames (" + std::string(std::strerror(error)) + ")");
            }
            p += n;
            left -= static_cast<std::size_t>(n);
        }
    }

    /// Closes ffmpeg's input and waits for it; returns its exit status (−1: killed or lost).
    int wait() noexcept {
        if (m_pipe >= 0) {
            ::close(m_pipe);
            m_pipe = -1;
        }
        if (m_pid <= 0) return m_exit;
        int status = 0;
        while (::waitpid(m_pid, &status, 0) < 0 && errno == EINTR) {
        }
        m_pid = -1;
        m_exit = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        return m_exit;
    }

    std::string failureMessage(int exit) {
        const std::string said = tail(m_stderr, 2000);
        return "ffmpeg " + (exit < 0 ? std::string("was killed") : "exited with status " + std::to_string(exit)) +
               " while writing '" + m_options.path + "'" + (said.empty() ? "" : ": " + said);
    }

    void commit() override {
        const int exit = wait();
        if (exit != 0) throw IoError(failureMessage(exit));
        if (std::rename(m_temporary.c_str(), m_options.path.c_str()) != 0)
            throw IoError("cannot move '" + m_temporary + "' to '" + m_options.path + "': " + std::strerror(errno));
        m_committed = true;
    }

    std::string explain(const std::string& worker_error) override {
        const int exit = wait();
        const bool ours = worker_error.rfind("cannot write '", 0) == 0; // not ffmpeg's failure: the folder
        return exit == 0 || ours ? worker_error : failureMessage(exit);
    }

    void discard() noexcept override {
        if (m_pid > 0) ::kill(m_pid, SIGTERM);
        wait();
        if (!m_committed) ::unlink(m_temporary.c_str());
    }

    VideoOptions m_options;
    std::string m_temporary;
    std::string m_folder; // of the video
    FILE* m_stderr = nullptr;
    int m_pipe = -1;
    pid_t m_pid = -1;
    int m_exit = -1;
    bool m_committed = false;
};

} // namespace

std::unique_ptr<FrameSink> openVideo(const VideoOptions& options) {
    if (options.width < 2 || options.height < 2 || options.width % 2 != 0 || options.height % 2 != 0)
        throw ConfigError("an H.264 (yuv420p) video needs an even width and height, got " + std::to_string(options.width) + " x " +
                          std::to_string(options.height));
    if (!(options.fps > 0.0) || options.fps > 1000.0) throw ConfigError("--fps: must be > 0 and <= 1000");
    return std::make_unique<VideoSink>(options);
}

std::unique_ptr<FrameSink> openPngSequence(const std::string& directory, int level) {
    return std::make_unique<PngSequenceSink>(directory, level);
}

std::string pngSequenceName(std::int64_t index) {
    char name[40];
    std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(index));
    return name;
}

std::string findProgram(const std::string& program) {
    auto runnable = [](const std::string& path) {
        struct stat info {};
        return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode) && ::access(path.c_str(), X_OK) == 0;
    };
    if (program.empty()) return {};
    if (program.find('/') != std::string::npos) return runnable(program) ? program : std::string();
    const char* path = std::getenv("PATH");
    std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
    std::stringstream in(dirs);
    for (std::string dir; std::getline(in, dir, ':');) {
        const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;
        if (runnable(candidate)) return candidate;
    }
    return {};
}

} // namespace particles
