// render_bench: milliseconds per frame of FrameRenderer (OSMesa / llvmpipe), readback included.
//
//   render_bench [--disks 100000,1000000] [--size 1280x720,1920x1080] [--method all|auto|points|binned]
//                [--frames 15] [--warmup 2] [--overlays grid,outlines,contacts] [--legend]
//
// --disks and --size pair up (the first count with the first size, …; one size serves every
// count). The disks are a jittered hexagonal pile of radii 1–1.5 filling a world shaped like the
// frame (about 60 % of the pixels covered, as a settled pile), with speeds spread over the colour
// scale. Each configuration draws `warmup` frames (shader compilation happens in the first), then
// `frames` timed ones; the disks move a little between frames, as in a video.
//
// Printed per configuration: median and minimum wall time per frame, its split (prepare on the
// CPU, GL draw + readback, legend), and the process CPU time per frame (all threads, llvmpipe's
// included) — the figure that does not depend on how loaded a shared machine is.

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "particles/render.hpp"

namespace {

using namespace particles;

std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

double cpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

struct Pile {
    RenderSubject subject;
    Snapshot snapshot;
};

/// N disks on a jittered hexagonal lattice filling a world of the frame's aspect ratio.
Pile makePile(std::size_t n, int width, int height) {
    const double pitch = 3.06; // touching for the largest radius, 1.5
    const double aspect = static_cast<double>(width) / height;
    const double row_height = pitch * std::sqrt(3.0) / 2.0;
    const auto cols = static_cast<std::size_t>(std::ceil(std::sqrt(n * aspect * row_height / pitch)));
    const std::size_t rows = (n + cols - 1) / cols;
    Pile p;
    p.subject.world_size = {cols * pitch + pitch, rows * row_height + pitch};
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> radius(1.0, 1.5), jitter(-0.02, 0.02), speed(0.0, 1.0), angle(0.0, 6.283185307179586);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = k % cols, j = k / cols;
        const double x = pitch * (i + 0.5 + 0.5 * (j % 2)) + jitter(rng), y = row_height * j + pitch / 2 + jitter(rng);
        const double v = speed(rng), a = angle(rng);
        p.subject.radius.push_back(radius(rng));
        p.snapshot.position.insert(p.snapshot.position.end(), {x, y});
        p.snapshot.velocity.insert(p.snapshot.velocity.end(), {v * std::cos(a), v * std::sin(a)});
    }
    return p;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    std::vector<std::string> disks = {"100000", "1000000"}, sizes = {"1280x720", "1920x1080"}, methods = {"points", "binned"};
    std::string overlays;
    int frames = 15, warmup = 2;
    bool legend = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "render_bench: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--disks") disks = split(value());
        else if (a == "--size") sizes = split(value());
        else if (a == "--method") {
            const std::string m = value();
            methods = m == "all" ? std::vector<std::string>{"points", "binned"} : split(m);
        } else if (a == "--frames") frames = std::max(1, std::atoi(value().c_str()));
        else if (a == "--warmup") warmup = std::max(0, std::atoi(value().c_str()));
        else if (a == "--overlays") overlays = value();
        else if (a == "--legend") legend = true;
        else {
            std::fprintf(stderr, "usage: render_bench [--disks N,…] [--size WxH,…] [--method all|auto|points|binned] "
                                 "[--frames R] [--warmup K] [--overlays grid,outlines,contacts] [--legend]\n");
            return 2;
        }
    }
    const char* lp = std::getenv("LP_NUM_THREADS");
    std::printf("# render_bench: %u hardware threads, LP_NUM_THREADS=%s, %d timed frames after %d warm-up\n",
                std::thread::hardware_concurrency(), lp ? lp : "(unset: one raster thread per core)", frames, warmup);
    std::printf("%9s %10s %7s %10s %8s %8s %8s %8s %8s %9s\n", "disks", "frame", "method", "median_ms", "min_ms", "prep_ms",
                "gl_ms", "legend_ms", "cpu_ms", "fps");
    bool described = false;
    for (std::size_t c = 0; c < disks.size(); ++c) {
        const std::size_t n = std::stoul(disks[c]);
        const std::string& size = sizes[std::min(c, sizes.size() - 1)];
        int width = 0, height = 0;
        if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2) {
            std::fprintf(stderr, "render_bench: --size %s: expected WxH\n", size.c_str());
            return 2;
        }
        Pile pile = makePile(n, width, height);
        for (const auto& method_name : methods) {
            RenderOptions o;
            o.width = width;
            o.height = height;
            o.max_speed = 1.0;
            o.legend = legend;
            o.method = diskMethodFromString(method_name);
            for (const auto& overlay : split(overlays)) {
                o.grid = o.grid || overlay == "grid";
                o.outlines = o.outlines || overlay == "outlines";
                o.contacts = o.contacts || overlay == "contacts";
            }
            auto renderer = FrameRenderer::create(o, pile.subject);
            if (!described) {
                std::printf("# %s\n", renderer->glDescription().c_str());
                described = true;
            }
            Image image;
            std::vector<double> wall, prep, gl, leg;
            double cpu = 0.0;
            for (int k = 0; k < warmup + frames; ++k) {
                // Move every disk a little, as between two frames of a video.
                for (std::size_t i = 0; i < pile.snapshot.position.size(); ++i) pile.snapshot.position[i] += (k % 2 ? 0.01 : -0.01);
                const double c0 = cpuSeconds();
                const auto t0 = std::chrono::steady_clock::now();
                renderer->render(pile.snapshot, image);
                const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                if (k < warmup) continue;
                cpu += cpuSeconds() - c0;
                wall.push_back(t);
                prep.push_back(1e3 * renderer->times().prepare);
                gl.push_back(1e3 * renderer->times().draw);
                leg.push_back(1e3 * renderer->times().legend);
            }
            const double med = median(wall);
            std::printf("%9zu %10s %7s %10.1f %8.1f %8.1f %8.1f %8.2f %8.1f %9.1f\n", n, size.c_str(), toString(renderer->method()), med,
                        *std::min_element(wall.begin(), wall.end()), median(prep), median(gl), median(leg), 1e3 * cpu / frames,
                        1e3 / med);
            std::fflush(stdout);
        }
    }
    return 0;
}
