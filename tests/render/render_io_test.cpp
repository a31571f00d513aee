// Output and input of the renderer: PNG files (read back by an independent decoder), the PNG
// sequence and ffmpeg sinks (nothing under the final name until finished; clear errors), and the
// trajectory reader behind `render --from`.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "particles/errors.hpp"
#include "particles/h5md.hpp"
#include "particles/render.hpp"
#include "png_reader.hpp"

namespace particles::test {
namespace {

namespace fs = std::filesystem;

class RenderIo : public ::testing::Test {
protected:
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "particles-render-XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        m_dir = pattern;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(m_dir, ec);
    }
    std::string path(const std::string& name) const { return (m_dir / name).string(); }
    std::vector<std::string> files() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(m_dir)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }
    fs::path m_dir;
};

Image noise(int w, int h, unsigned seed) {
    Image image;
    image.resize(w, h);
    std::mt19937 rng(seed);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            image.set(x, y, Rgba8{static_cast<std::uint8_t>(x * 7 + (rng() & 3)), static_cast<std::uint8_t>(y * 5),
                                  static_cast<std::uint8_t>(rng()), 255});
    return image;
}

TEST_F(RenderIo, PngRoundTripsAtEveryLevel) {
    const Image image = noise(37, 23, 1);
    for (int level : {0, 1, 6, 9}) {
        const std::string file = path("level" + std::to_string(level) + ".png");
        writePng(file, image, level);
        const Image back = readPng(file);
        ASSERT_EQ(back.width, image.width);
        ASSERT_EQ(back.height, image.height);
        EXPECT_EQ(back.rgba, image.rgba) << "level " << level;
    }
    // Nothing but the finished files: the temporary names are gone.
    EXPECT_EQ(files(), (std::vector<std::string>{"level0.png", "level1.png", "level6.png", "level9.png"}));
}

TEST_F(RenderIo, PngIntoAMissingFolderIsAnIoError) {
    EXPECT_THROW(writePng(path("no/such/folder/a.png"), noise(4, 4, 2)), IoError);
    EXPECT_TRUE(files().empty());
}

TEST_F(RenderIo, PngSequenceWritesNumberedWholeFiles) {
    auto sink = openPngSequence(path("frames"));
    for (int k = 0; k < 3; ++k) sink->write(noise(16, 8, k));
    sink->finish();
    EXPECT_EQ(sink->framesWritten(), 3);
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(m_dir / "frames")) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"frame_000000.png", "frame_000001.png", "frame_000002.png"}));
    EXPECT_EQ(readPng(path("frames/frame_000002.png")).rgba, noise(16, 8, 2).rgba);
}

TEST_F(RenderIo, VideoNeedsAnEvenSizeAndFfmpeg) {
    VideoOptions v;
    v.path = path("a.mp4");
    v.width = 15;
    v.height = 8;
    EXPECT_THROW(openVideo(v), ConfigError);
    v.width = 16;
    v.ffmpeg = "particles-no-such-ffmpeg";
    try {
        openVideo(v);
        FAIL() << "no error";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("not found on PATH"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(files().empty());
}

TEST_F(RenderIo, VideoAppearsOnlyWhenFinished) {
    if (findProgram("ffmpeg").empty()) GTEST_SKIP() << "no ffmpeg";
    VideoOptions v;
    v.path = path("clip.mp4");
    v.width = 32;
    v.height = 16;
    {
        auto sink = openVideo(v);
        sink->write(noise(32, 16, 1));
        sink->write(noise(32, 16, 2));
        EXPECT_FALSE(fs::exists(v.path));
        sink->finish();
    }
    EXPECT_TRUE(fs::exists(v.path));
    EXPECT_EQ(files(), (std::vector<std::string>{"clip.mp4"}));
    // Abandoned (an error elsewhere): no file, no temporary left.
    v.path = path("abandoned.mp4");
    {
        auto sink = openVideo(v);
        sink->write(noise(32, 16, 3));
    }
    EXPECT_EQ(files(), (std::vector<std::string>{"clip.mp4"}));
}

TEST_F(RenderIo, FfmpegFailingIsReportedWithItsWords) {
    // A stand-in that reads a little and fails as a full disk would.
    const std::string fake = path("fake-ffmpeg");
    {
        std::ofstream out(fake);
        out << "#!/bin/sh\nhead -c 100 > /dev/null\necho 'av_interleaved_write_frame(): No space left on device' >&2\nexit 1\n";
    }
    ::chmod(fake.c_str(), 0755);
    VideoOptions v;
    v.path = path("full.mp4");
    v.width = 64;
    v.height = 64;
    v.ffmpeg = fake;
    auto sink = openVideo(v);
    std::string message;
    try {
        for (int k = 0; k < 50; ++k) sink->write(noise(64, 64, k));
        sink->finish();
    } catch (const IoError& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("No space left on device"), std::string::npos) << message;
    EXPECT_NE(message.find("status 1"), std::string::npos) << message;
    EXPECT_EQ(files(), (std::vector<std::string>{"fake-ffmpeg"}));
}

TEST_F(RenderIo, TrajectoryFramesReadBack) {
    RunParameters parameters;
    parameters.scene_toml = "# none\n";
    parameters.backend = "serial";
    parameters.box = {40.0, 20.0};
    ParticleConstants constants;
    constants.radius = {1.0, 2.0, 0.5};
    constants.mass = {1.0, 1.0, 1.0};
    const std::string file = path("t.h5");
    {
        auto writer = H5mdWriter::create(file, parameters, constants);
        for (int k = 0; k < 4; ++k) {
            Snapshot s;
            s.step = 10 * k;
            s.time = 0.5 * k;
            s.position = {1.0 + k, 2.0, 3.0, 4.0 + k, 5.0, 6.0};
            s.velocity = {0.1 * k, 0.0, 0.0, 0.2, 0.3, 0.0};
            writer->writeFrame(s);
        }
        writer->close();
    }
    auto reader = TrajectoryReader::open(file);
    EXPECT_EQ(reader->frameCount(), 4);
    EXPECT_EQ(reader->particleCount(), 3u);
    EXPECT_TRUE(reader->hasVelocity());
    EXPECT_EQ(reader->radius(), constants.radius);
    EXPECT_EQ(reader->box(), (std::array<double, 2>{40.0, 20.0}));
    EXPECT_EQ(reader->sceneToml(), "# none\n");
    EXPECT_EQ(reader->step(3), 30);
    EXPECT_DOUBLE_EQ(reader->time(2), 1.0);
    Snapshot s;
    reader->read(2, s);
    EXPECT_EQ(s.step, 20);
    EXPECT_EQ(s.position, (std::vector<double>{3.0, 2.0, 3.0, 6.0, 5.0, 6.0}));
    EXPECT_EQ(s.velocity, (std::vector<double>{0.2, 0.0, 0.0, 0.2, 0.3, 0.0}));
    EXPECT_THROW(reader->read(4, s), IoError);
}

TEST_F(RenderIo, TrajectoryErrorsNameTheFile) {
    auto message = [](const std::string& file) {
        try {
            TrajectoryReader::open(file);
        } catch (const IoError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(path("missing.h5")).find("no such file"), std::string::npos);
    {
        std::ofstream(path("text.h5")) << "not hdf5\n";
    }
    EXPECT_NE(message(path("text.h5")).find("not an HDF5 file"), std::string::npos) << message(path("text.h5"));
}

} // namespace
} // namespace particles::test
