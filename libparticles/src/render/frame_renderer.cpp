// The OpenGL 3.3 core renderer behind FrameRenderer (particles/render.hpp).
//
// One frame, in order (each stage depends on the one before):
//   prepare   CPU: sprites (pixel centre, pixel radius, 8-bit colour) of the disks in the frame;
//             sorted by tile (points) or binned into cells (binned); contact pairs; line lists
//             (after the grid lines and the subject's line triangles, both made once at creation).
//   draw      GL: into the renderer's framebuffer object — background and letterbox, the disks,
//             the big disks as instanced quads, grid lines, the subject's lines (triangles,
//             scissored to the world), contact / attractor lines — then glReadPixels. Window y
//             is the image row (row 0 at the top): world y is flipped on the CPU, so the
//             read-back rows are already in image order, with no flip anywhere.
//   legend    CPU: colour scale and time, into the read-back image, outside the world where a
//             letterbox band has room (render/legend.hpp).
//
// State that makes llvmpipe slow, and what is done about it (measured with perf/render_bench;
// README, "particles render"):
//   - per-primitive setup runs on the calling thread, only rasterisation is threaded: binned
//     mode draws one triangle for all disks;
//   - disks in id order scatter every 64 × 64 tile's commands over the whole scene: points mode
//     sorts them by tile first (about 2× faster);
//   - no depth or stencil buffer, no blending, no multisampling; the fragment shaders only
//     discard outside the circle (points) or loop over a cell's few disks (binned);
//   - triangles (two per disk, or instanced quads) cost about 4× point sprites in the draw
//     module and are used only for disks too large for either method;
//   - llvmpipe allocates its bins afresh for every frame and frees them after; glibc then hands
//     the top of the heap back to the kernel (trim threshold 128 KiB) and the next frame faults
//     every page in again. That tripled the cost of a 100,000-disk frame; keepFreedMemory()
//     raises the thresholds once per process (unless the user set MALLOC_*_ variables).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "particles/errors.hpp"
#include "particles/render.hpp"
#include "render/disk_layout.hpp"
#include "render/fp_traps.hpp"
#include "render/gl_context.hpp"
#include "render/gl_functions.hpp"
#include "render/legend.hpp"
#include "render/line_layout.hpp"

namespace particles {
namespace detail {
namespace {

/// Binned mode is chosen (DiskMethod::Auto) when there are fewer pixels per disk than this.
/// Measured (perf/render_bench, one raster thread, CPU time per 1280 × 720 frame): binned costs
/// 19–23 ms whatever the count (about 20 ns a pixel), points 5 ms at 4,000 disks, 11 ms at
/// 40,000, 31 ms at 100,000 — and binned's cost is all in llvmpipe's raster threads, while a
/// point's setup runs on the calling thread. The crossover is near 12 pixels a disk.
constexpr double kBinnedBelowPixelsPerDisk = 12.0;

constexpr const char* kDiskVertexShader = R"(
layout(location = 0) in vec2 a_centre;
layout(location = 1) in float a_radius;
layout(location = 2) in vec4 a_colour;
uniform vec2 u_to_ndc;
flat out vec4 v_colour;
flat out float v_radius;
#ifdef QUADS
out vec2 v_offset;
#endif
void main() {
    v_colour = a_colour;
    v_radius = a_radius;
#ifdef QUADS
    // Triangle strip (-1,-1) (1,-1) (-1,1) (1,1), half a pixel beyond the disk on each side.
    vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
    v_offset = corner * (a_radius + 0.5);
    gl_Position = vec4((a_centre + v_offset) * u_to_ndc - 1.0, 0.0, 1.0);
#else
    gl_Position = vec4(a_centre * u_to_ndc - 1.0, 0.0, 1.0);
    gl_PointSize = 2.0 * a_radius;
#endif
}
)";

constexpr const char* kDiskFragmentShader = R"(
flat in vec4 v_colour;
flat in float v_radius;
#ifdef QUADS
in vec2 v_offset;
#endif
uniform vec4 u_outline;
out vec4 o_colour;
void main() {
#ifdef QUADS
    float q = dot(v_offset, v_offset) / (v_radius * v_radius);
#else
    vec2 d = gl_PointCoord - vec2(0.5);
    float q = 4.0 * dot(d, d);
#endif
    if (q > 1.0) discard;
#ifdef OUTLINES
    float inner = max(v_radius - OUTLINE_WIDTH, 0.0) / v_radius;
    o_colour = q > inner * inner ? u_outline : v_colour;
#else
    o_colour = v_colour;
#endif
}
)";

constexpr const char* kFullScreenVertexShader = R"(
void main() {
    vec2 c = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(c * 2.0 - 1.0, 0.0, 1.0);
}
)";

// For each pixel: the 2 x 2 cells around it hold every disk that can cover it (cell side >= 2r).
// The disk whose centre is nearest, relative to its radius, wins an overlap.
constexpr const char* kBinnedFragmentShader = R"(
uniform usamplerBuffer u_ranges;
uniform usamplerBuffer u_disks;
uniform float u_inv_cell;
uniform ivec2 u_cells;
uniform ivec4 u_world;
uniform vec4 u_background;
uniform vec4 u_letterbox;
uniform vec4 u_outline;
out vec4 o_colour;
void main() {
    vec2 p = gl_FragCoord.xy;
    ivec2 c0 = clamp(ivec2(floor(p * u_inv_cell - 0.5)), ivec2(0), u_cells - 2);
    float best = 1.0;
    uvec4 winner = uvec4(0u);
    bool found = false;
    uvec4 ranges = texelFetch(u_ranges, c0.y * u_cells.x + c0.x);
    for (int row = 0; row < 2; ++row) {
        uvec2 range = row == 0 ? ranges.xy : ranges.zw;
        for (int i = int(range.x); i < int(range.y); ++i) {
            uvec4 d = texelFetch(u_disks, i);
            vec2 offset = p - vec2(uintBitsToFloat(d.x), uintBitsToFloat(d.y));
            float q = dot(offset, offset) * uintBitsToFloat(d.z);
            if (q <= best) {
                best = q;
                winner = d;
                found = true;
            }
        }
    }
    if (!found) {
        ivec2 pixel = ivec2(p);
        bool inside = all(greaterThanEqual(pixel, u_world.xy)) && all(lessThan(pixel, u_world.zw));
        o_colour = inside ? u_background : u_letterbox;
        return;
    }
    vec4 colour = vec4((uvec4(winner.w) >> uvec4(0u, 8u, 16u, 24u)) & 0xFFu) / 255.0;
#ifdef OUTLINES
    float r = inversesqrt(uintBitsToFloat(winner.z));
    float inner = max(r - OUTLINE_WIDTH, 0.0) / r;
    if (best > inner * inner) colour = u_outline;
#endif
    o_colour = colour;
}
)";

constexpr const char* kLineVertexShader = R"(
layout(location = 0) in vec2 a_position;
uniform vec2 u_to_ndc;
void main() { gl_Position = vec4(a_position * u_to_ndc - 1.0, 0.0, 1.0); }
)";

constexpr const char* kLineFragmentShader = R"(
uniform vec4 u_colour;
out vec4 o_colour;
void main() { o_colour = u_colour; }
)";

/// Keeps freed heap memory in the process (see the file comment): llvmpipe's per-frame bins
/// then reuse the same pages. Up to 512 MiB stays mapped after a large frame; blocks up to
/// 64 MiB come from the heap instead of a fresh mmap each time.
void keepFreedMemory() {
#if defined(__GLIBC__)
    static std::once_flag once;
    std::call_once(once, [] {
        if (std::getenv("MALLOC_TRIM_THRESHOLD_") == nullptr) mallopt(M_TRIM_THRESHOLD, 512 << 20);
        if (std::getenv("MALLOC_MMAP_THRESHOLD_") == nullptr) mallopt(M_MMAP_THRESHOLD, 64 << 20);
    });
#endif
}

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

class GlFrameRenderer final : public FrameRenderer {
public:
    GlFrameRenderer(const RenderOptions& options, RenderSubject subject)
        : m_options(options), m_subject(std::move(subject)),
          m_mapping(FrameMapping::fit(m_subject.world_size, options.width, options.height)),
          m_colormap(Colormap::byName(options.colormap)) {
        keepFreedMemory();
        FloatingPointTrapsOff traps_off;
        m_context = createOsmesaContext();
        m_gl.load(*m_context);
        try {
            setUp();
        } catch (...) {
            tearDown();
            throw;
        }
        chooseMethod();
        makeStaticColours();
        if (m_options.legend) {
            int groups = 0;
            for (std::uint32_t g : m_subject.group) groups = std::max(groups, static_cast<int>(g) + 1);
            m_legend = legendContent(m_options, m_subject.radius.size(), groups);
            m_legend_layout = layoutLegend(m_mapping, m_legend);
        }
        if (m_options.grid) makeGridLines();
        m_line_begin = m_static_lines.size();
        const double line_width = m_options.line_width > 0.0 ? m_options.line_width : autoLineWidth(options.width, options.height);
        appendLineTriangles(m_subject.lines, m_subject.world_size, m_mapping, line_width, m_static_lines);
    }

    ~GlFrameRenderer() override {
        FloatingPointTrapsOff traps_off;
        try {
            m_context->makeCurrent();
        } catch (...) {
            return; // the context goes with its objects
        }
        tearDown();
    }

    using FrameRenderer::render;
    void render(const Snapshot& snapshot, Image& out, const std::vector<double>& force) override {
        const std::size_t n = m_subject.radius.size();
        if (snapshot.position.size() != 2 * n || snapshot.velocity.size() != 2 * n)
            throw ConfigError("render: the snapshot holds " + std::to_string(snapshot.position.size() / 2) +
                              " particles, the renderer was made for " + std::to_string(n));
        if (m_options.color_by == ColorBy::Force && force.size() != n)
            throw ConfigError("render: color_by = force needs one force per disk, got " + std::to_string(force.size()) +
                              " for " + std::to_string(n));
        if (m_options.color_by == ColorBy::Spin && snapshot.angular_velocity.size() != n)
            throw ConfigError("render: color_by = spin needs each disk's angular velocity, which only a scene with "
                              "friction (contacts, walls or segments) has");
        const auto t0 = std::chrono::steady_clock::now();
        if (m_options.color_by == ColorBy::Force) {
            const double inv_max = 1.0 / m_options.max_force;
            const auto& lut = m_colormap.samples();
            for (std::size_t i = 0; i < n; ++i) m_colours[i] = packColour(lut[Colormap::sampleIndex(force[i] * inv_max)]);
        } else if (m_options.color_by == ColorBy::Spin) {
            const double inv_max = 1.0 / m_options.max_spin;
            const auto& lut = m_colormap.samples();
            for (std::size_t i = 0; i < n; ++i)
                m_colours[i] = packColour(lut[Colormap::sampleIndex(std::abs(snapshot.angular_velocity[i]) * inv_max)]);
        }
        prepare(snapshot);
        const auto t1 = std::chrono::steady_clock::now();
        out.resize(m_options.width, m_options.height);
        {
            FloatingPointTrapsOff traps_off;
            m_context->makeCurrent();
            draw(out);
        }
        const auto t2 = std::chrono::steady_clock::now();
        if (m_options.legend) drawLegend(out, m_colormap, m_legend, m_legend_layout, snapshot.time);
        const auto t3 = std::chrono::steady_clock::now();
        m_times = RenderTimes{seconds(t0, t1), seconds(t1, t2), seconds(t2, t3)};
    }

    DiskMethod method() const override { return m_method; }
    const FrameMapping& mapping() const override { return m_mapping; }
    const RenderTimes& times() const override { return m_times; }
    std::string glDescription() const override { return m_description; }

private:
    // --- set-up ------------------------------------------------------------------------------

    GLuint compile(GLenum type, const std::string& source, const char* name) {
        const GLuint shader = m_gl.CreateShader(type);
        const char* text = source.c_str();
        m_gl.ShaderSource(shader, 1, &text, nullptr);
        m_gl.CompileShader(shader);
        GLint ok = GL_FALSE;
        m_gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
        if (ok != GL_TRUE) {
            char log[2048] = {};
            m_gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
            m_gl.DeleteShader(shader);
            throw IoError(std::string("cannot compile the ") + name + " shader: " + log);
        }
        return shader;
    }

    GLuint program(const std::string& defines, const char* vertex, const char* fragment, const char* name) {
        const std::string prefix = "#version 330 core\n#define OUTLINE_WIDTH " + std::to_string(kOutlineWidthPx) + "\n" + defines;
        const GLuint vs = compile(GL_VERTEX_SHADER, prefix + vertex, name);
        const GLuint fs = compile(GL_FRAGMENT_SHADER, prefix + fragment, name);
        const GLuint p = m_gl.CreateProgram();
        m_gl.AttachShader(p, vs);
        m_gl.AttachShader(p, fs);
        m_gl.LinkProgram(p);
        m_gl.DeleteShader(vs);
        m_gl.DeleteShader(fs);
        GLint ok = GL_FALSE;
        m_gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
        if (ok != GL_TRUE) {
            char log[2048] = {};
            m_gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
            m_gl.DeleteProgram(p);
            throw IoError(std::string("cannot link the ") + name + " shader: " + log);
        }
        m_programs.push_back(p);
        return p;
    }

    GLuint pointProgram() {
        if (m_point_program == 0) m_point_program = diskProgram("", "point sprite");
        return m_point_program;
    }
    GLuint quadProgram() {
        if (m_quad_program == 0) m_quad_program = diskProgram("#define QUADS 1\n", "quad");
        return m_quad_program;
    }
    GLuint binnedProgram() {
        if (m_binned_program == 0) {
            m_binned_program = diskProgram("", "binned", kFullScreenVertexShader, kBinnedFragmentShader);
            m_gl.Uniform1i(m_gl.GetUniformLocation(m_binned_program, "u_ranges"), 0);
            m_gl.Uniform1i(m_gl.GetUniformLocation(m_binned_program, "u_disks"), 1);
            m_gl.Uniform4i(m_gl.GetUniformLocation(m_binned_program, "u_world"), m_mapping.x0, m_mapping.y0, m_mapping.x1,
                           m_mapping.y1);
        }
        return m_binned_program;
    }
    GLuint lineProgram() {
        if (m_line_program == 0) {
            m_line_program = program("", kLineVertexShader, kLineFragmentShader, "line");
            setUniforms(m_line_program);
        }
        return m_line_program;
    }
    GLuint diskProgram(const std::string& defines, const char* name, const char* vertex = kDiskVertexShader,
                       const char* fragment = kDiskFragmentShader) {
        const GLuint p = program((m_options.outlines ? "#define OUTLINES 1\n" : "") + defines, vertex, fragment, name);
        setUniforms(p); // leaves p in use
        return p;
    }

    void setUniforms(GLuint p) {
        m_gl.UseProgram(p);
        auto colour = [&](const char* name, Rgba8 c) {
            m_gl.Uniform4f(m_gl.GetUniformLocation(p, name), c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, c.a / 255.0f);
        };
        m_gl.Uniform2f(m_gl.GetUniformLocation(p, "u_to_ndc"), 2.0f / m_options.width, 2.0f / m_options.height);
        const FramePalette& palette = m_colormap.palette();
        colour("u_outline", palette.outline);
        colour("u_background", palette.background);
        colour("u_letterbox", palette.letterbox);
    }

    void setUp() {
        const char* renderer = reinterpret_cast<const char*>(m_gl.GetString(GL_RENDERER));
        const char* version = reinterpret_cast<const char*>(m_gl.GetString(GL_VERSION));
        m_description = std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
        GLint major = 0, minor = 0;
        m_gl.GetIntegerv(GL_MAJOR_VERSION, &major);
        m_gl.GetIntegerv(GL_MINOR_VERSION, &minor);
        if (major * 10 + minor < 33) throw IoError("OpenGL 3.3 is needed, the context is " + m_description);

        GLint max_size = 0, viewport[2] = {0, 0};
        m_gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
        m_gl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
        const int limit = std::min<int>(max_size, std::min(viewport[0], viewport[1]));
        if (m_options.width > limit || m_options.height > limit)
            throw ConfigError("render: " + std::to_string(m_options.width) + " x " + std::to_string(m_options.height) +
                              " is larger than this OpenGL allows (" + std::to_string(limit) + " a side)");
        GLfloat point_range[2] = {1.0f, 1.0f};
        m_gl.GetFloatv(GL_POINT_SIZE_RANGE, point_range);
        m_max_point_radius = point_range[1] / 2.0f;
        GLint max_texels = 0;
        m_gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
        m_max_texels = static_cast<std::size_t>(std::max(max_texels, 0));

        m_gl.GenFramebuffers(1, &m_framebuffer);
        m_gl.BindFramebuffer(GL_FRAMEBUFFER, m_framebuffer);
        m_gl.GenRenderbuffers(1, &m_colour_buffer);
        m_gl.BindRenderbuffer(GL_RENDERBUFFER, m_colour_buffer);
        m_gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, m_options.width, m_options.height);
        m_gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m_colour_buffer);
        if (m_gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw IoError("cannot make a " + std::to_string(m_options.width) + " x " + std::to_string(m_options.height) +
                          " RGBA8 framebuffer");
        m_gl.Viewport(0, 0, m_options.width, m_options.height);
        m_gl.Disable(GL_BLEND);
        m_gl.Disable(GL_DEPTH_TEST);
        m_gl.Disable(GL_DITHER);
        m_gl.Disable(GL_CULL_FACE);
        m_gl.Enable(GL_PROGRAM_POINT_SIZE);
        // GL_PACK_ALIGNMENT stays 4: RGBA8 rows are 4-byte aligned anyway, and 1 sends
        // glReadPixels down a slow per-pixel path in Mesa.

        // Programs are compiled when first needed (pointProgram() …): a renderer uses one disk
        // method, and quads and lines only with large disks or overlays; each compilation costs
        // llvmpipe tens of milliseconds.

        // Disks: one buffer of DiskSprite, read per vertex (points) or per instance (quads).
        m_gl.GenBuffers(1, &m_sprite_buffer);
        m_gl.GenBuffers(1, &m_big_buffer);
        m_gl.GenVertexArrays(1, &m_point_vao);
        m_gl.GenVertexArrays(1, &m_quad_vao);
        for (const auto& [vao, buffer, divisor] : {std::tuple{m_point_vao, m_sprite_buffer, 0u}, std::tuple{m_quad_vao, m_big_buffer, 1u}}) {
            m_gl.BindVertexArray(vao);
            m_gl.BindBuffer(GL_ARRAY_BUFFER, buffer);
            const auto stride = static_cast<GLsizei>(sizeof(DiskSprite));
            m_gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(0));
            m_gl.VertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(8));
            m_gl.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<const void*>(12));
            for (GLuint a = 0; a < 3; ++a) {
                m_gl.EnableVertexAttribArray(a);
                m_gl.VertexAttribDivisor(a, divisor);
            }
        }
        m_gl.GenBuffers(1, &m_line_buffer);
        m_gl.GenVertexArrays(1, &m_line_vao);
        m_gl.BindVertexArray(m_line_vao);
        m_gl.BindBuffer(GL_ARRAY_BUFFER, m_line_buffer);
        m_gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex2), reinterpret_cast<const void*>(0));
        m_gl.EnableVertexAttribArray(0);
        m_gl.GenVertexArrays(1, &m_empty_vao);

        // Binned: the cell ranges and the disks, both RGBA32UI buffer textures.
        m_gl.GenBuffers(2, m_texel_buffers);
        m_gl.GenTextures(2, m_textures);
        const GLenum formats[2] = {GL_RGBA32UI, GL_RGBA32UI};
        for (int k = 0; k < 2; ++k) {
            m_gl.BindBuffer(GL_TEXTURE_BUFFER, m_texel_buffers[k]);
            m_gl.BufferData(GL_TEXTURE_BUFFER, 16, nullptr, GL_STREAM_DRAW);
            m_gl.ActiveTexture(GL_TEXTURE0 + k);
            m_gl.BindTexture(GL_TEXTURE_BUFFER, m_textures[k]);
            m_gl.TexBuffer(GL_TEXTURE_BUFFER, formats[k], m_texel_buffers[k]);
        }
        m_gl.check("setting up the renderer");
    }

    void tearDown() {
        if (!m_gl.DeleteProgram) return;
        for (GLuint p : m_programs) m_gl.DeleteProgram(p);
        m_programs.clear();
        const GLuint buffers[] = {m_sprite_buffer, m_big_buffer, m_line_buffer, m_texel_buffers[0], m_texel_buffers[1]};
        m_gl.DeleteBuffers(5, buffers);
        const GLuint vaos[] = {m_point_vao, m_quad_vao, m_line_vao, m_empty_vao};
        m_gl.DeleteVertexArrays(4, vaos);
        m_gl.DeleteTextures(2, m_textures);
        m_gl.DeleteRenderbuffers(1, &m_colour_buffer);
        m_gl.DeleteFramebuffers(1, &m_framebuffer);
    }

    void chooseMethod() {
        // Radii in pixels, as drawn.
        std::vector<double> r;
        r.reserve(m_subject.radius.size());
        for (double radius : m_subject.radius) r.push_back(std::max(radius * m_mapping.scale, kMinDiskRadiusPx));
        double r_max = kMinDiskRadiusPx, r_median = kMinDiskRadiusPx;
        if (!r.empty()) {
            r_max = *std::max_element(r.begin(), r.end());
            std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
            r_median = r[r.size() / 2];
        }
        // Binned cells are 2·r_cut wide: a few much larger disks must not make every cell hold
        // hundreds of small ones, so disks above 3× the median radius are drawn as quads.
        m_r_cut = static_cast<float>(std::min(r_max, 3.0 * r_median)) * (1.0f + 1e-6f);
        m_method = m_options.method;
        if (m_method == DiskMethod::Auto) {
            const double pixels = static_cast<double>(m_options.width) * m_options.height;
            m_method = static_cast<double>(m_subject.radius.size()) * kBinnedBelowPixelsPerDisk >= pixels ? DiskMethod::Binned
                                                                                                        : DiskMethod::Points;
        }
        if (m_method == DiskMethod::Binned && m_subject.radius.size() > m_max_texels)
            throw ConfigError("render: " + std::to_string(m_subject.radius.size()) +
                              " disks are more than this OpenGL's texture buffers hold (" + std::to_string(m_max_texels) + ")");
    }

    /// The colour of each disk when it does not change from frame to frame (group, id); the
    /// force colours' table, refilled by render().
    void makeStaticColours() {
        const std::size_t n = m_subject.radius.size();
        switch (m_options.color_by) {
        case ColorBy::Speed: break;
        case ColorBy::Force: m_colours.assign(n, 0u); break;
        case ColorBy::Spin: m_colours.assign(n, 0u); break;
        case ColorBy::Id:
            m_colours.resize(n);
            for (std::size_t i = 0; i < n; ++i)
                m_colours[i] = packColour(m_colormap.at(n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0));
            break;
        case ColorBy::Group: {
            std::uint32_t groups = 0;
            for (std::uint32_t g : m_subject.group) groups = std::max(groups, g + 1);
            m_colours.resize(n);
            for (std::size_t i = 0; i < n; ++i)
                m_colours[i] = packColour(m_colormap.at(groups > 1 ? static_cast<double>(m_subject.group[i]) / (groups - 1) : 0.0));
            break;
        }
        }
    }

    void makeGridLines() {
        const GridGeometry g = GridGeometry::ofEngine(m_subject.world_size, m_subject.radius, m_subject.cell_range);
        const auto& m = m_mapping;
        // On pixel centres, so each line is one pixel wide wherever it falls.
        auto column = [&](double x) { return std::clamp(std::floor(m.pixelX(x)), double(m.x0), double(m.x1 - 1)) + 0.5; };
        auto row = [&](double y) { return std::clamp(std::floor(m.pixelY(y)), double(m.y0), double(m.y1 - 1)) + 0.5; };
        for (int i = 0; i <= g.cells_x; ++i) {
            const auto x = static_cast<float>(column(i * g.cell_x));
            m_static_lines.push_back({x, static_cast<float>(m.y0)});
            m_static_lines.push_back({x, static_cast<float>(m.y1)});
        }
        for (int j = 0; j <= g.cells_y; ++j) {
            const auto y = static_cast<float>(row(j * g.cell_y));
            m_static_lines.push_back({static_cast<float>(m.x0), y});
            m_static_lines.push_back({static_cast<float>(m.x1), y});
        }
    }

    // --- one frame ---------------------------------------------------------------------------

    void prepare(const Snapshot& snapshot) {
        computeSprites(snapshot, m_subject.radius, m_mapping, m_colormap, m_options.max_speed, m_sprites, m_colours);
        if (m_method == DiskMethod::Points)
            sortByTile(m_sprites, m_options.width, m_options.height, m_max_point_radius, m_sorted, m_big, m_scratch);
        else
            binSprites(m_sprites, m_options.width, m_options.height, m_r_cut, m_binned, m_big); // texels: in draw()

        m_lines = m_static_lines; // grid lines, then the subject's line triangles
        m_contact_begin = m_lines.size();
        if (m_options.contacts) {
            findContacts(snapshot.position, m_subject.radius, m_pairs, m_scratch);
            for (const auto& [i, j] : m_pairs) {
                m_lines.push_back({static_cast<float>(m_mapping.pixelX(snapshot.position[2 * i])),
                                   static_cast<float>(m_mapping.pixelY(snapshot.position[2 * i + 1]))});
                m_lines.push_back({static_cast<float>(m_mapping.pixelX(snapshot.position[2 * j])),
                                   static_cast<float>(m_mapping.pixelY(snapshot.position[2 * j + 1]))});
            }
        }
        m_attractor_begin = m_lines.size();
        if (m_subject.attractor.enabled && !m_subject.attractor.path.empty()) {
            const auto p = attractorPosition(m_subject.attractor, snapshot.time);
            const double cx = m_mapping.pixelX(p[0]), cy = m_mapping.pixelY(p[1]);
            const double r = m_subject.attractor.radius * m_mapping.scale;
            constexpr int kSegments = 96;
            constexpr double kTau = 6.283185307179586;
            for (int k = 0; k < kSegments; ++k) {
                const double a0 = kTau * k / kSegments, a1 = kTau * (k + 1) / kSegments;
                m_lines.push_back({static_cast<float>(cx + r * std::cos(a0)), static_cast<float>(cy + r * std::sin(a0))});
                m_lines.push_back({static_cast<float>(cx + r * std::cos(a1)), static_cast<float>(cy + r * std::sin(a1))});
            }
            const double arm = std::max(3.0, 0.15 * r);
            const auto fx = static_cast<float>(std::floor(cx) + 0.5), fy = static_cast<float>(std::floor(cy) + 0.5);
            m_lines.push_back({static_cast<float>(fx - arm), fy});
            m_lines.push_back({static_cast<float>(fx + arm), fy});
            m_lines.push_back({fx, static_cast<float>(fy - arm)});
            m_lines.push_back({fx, static_cast<float>(fy + arm)});
        }
    }

    static void upload(const GlFunctions& gl, GLenum target, GLuint buffer, std::size_t bytes, const void* data) {
        gl.BindBuffer(target, buffer);
        // A new store each frame: the driver need not wait for the previous frame to finish.
        gl.BufferData(target, static_cast<GLsizeiptr>(std::max<std::size_t>(bytes, 16)), bytes ? data : nullptr, GL_STREAM_DRAW);
    }

    /// Gives `buffer` a fresh store of `words` 32-bit words and lets `write` fill it in place.
    template <class Write>
    void writeMapped(GLuint buffer, std::size_t words, Write&& write) {
        const auto bytes = static_cast<GLsizeiptr>(std::max<std::size_t>(4 * words, 16));
        m_gl.BindBuffer(GL_TEXTURE_BUFFER, buffer);
        m_gl.BufferData(GL_TEXTURE_BUFFER, bytes, nullptr, GL_STREAM_DRAW);
        void* dst = m_gl.MapBufferRange(GL_TEXTURE_BUFFER, 0, bytes, GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_BUFFER_BIT);
        if (dst == nullptr) {
            m_gl.check("mapping a buffer");
            throw IoError("cannot map a GL buffer of " + std::to_string(bytes) + " bytes");
        }
        if (words > 0) write(static_cast<std::uint32_t*>(dst));
        m_gl.UnmapBuffer(GL_TEXTURE_BUFFER);
    }

    void colour(GLuint program, const char* name, Rgba8 c) {
        m_gl.Uniform4f(m_gl.GetUniformLocation(program, name), c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, c.a / 255.0f);
    }

    void draw(Image& out) {
        const auto& gl = m_gl;
        gl.BindFramebuffer(GL_FRAMEBUFFER, m_framebuffer);
        gl.Viewport(0, 0, m_options.width, m_options.height);
        if (m_method == DiskMethod::Points) {
            auto clear = [&](Rgba8 c) { gl.ClearColor(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, 1.0f); };
            clear(m_colormap.palette().letterbox);
            gl.Clear(GL_COLOR_BUFFER_BIT);
            gl.Enable(GL_SCISSOR_TEST);
            gl.Scissor(m_mapping.x0, m_mapping.y0, m_mapping.x1 - m_mapping.x0, m_mapping.y1 - m_mapping.y0);
            clear(m_colormap.palette().background);
            gl.Clear(GL_COLOR_BUFFER_BIT);
            gl.Disable(GL_SCISSOR_TEST);
            if (!m_sorted.empty()) {
                upload(gl, GL_ARRAY_BUFFER, m_sprite_buffer, m_sorted.size() * sizeof(DiskSprite), m_sorted.data());
                gl.UseProgram(pointProgram());
                gl.BindVertexArray(m_point_vao);
                gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(m_sorted.size()));
            }
        } else {
            // The full-screen pass writes every pixel: no clear needed. The two tables are
            // written straight into GL's buffers.
            writeMapped(m_texel_buffers[0], m_binned.rangeWords(), [&](std::uint32_t* dst) { writeRanges(m_binned, dst); });
            writeMapped(m_texel_buffers[1], m_binned.texelWords(),
                        [&](std::uint32_t* dst) { writeTexels(m_sprites, m_binned, dst, m_scratch); });
            const GLuint binned = binnedProgram();
            gl.UseProgram(binned);
            gl.Uniform1f(gl.GetUniformLocation(binned, "u_inv_cell"), 1.0f / m_binned.cell);
            gl.Uniform2i(gl.GetUniformLocation(binned, "u_cells"), m_binned.cells_x, m_binned.cells_y);
            for (int k = 0; k < 2; ++k) {
                gl.ActiveTexture(GL_TEXTURE0 + k);
                gl.BindTexture(GL_TEXTURE_BUFFER, m_textures[k]);
            }
            gl.BindVertexArray(m_empty_vao);
            gl.DrawArrays(GL_TRIANGLES, 0, 3);
        }
        if (!m_big.empty()) {
            upload(gl, GL_ARRAY_BUFFER, m_big_buffer, m_big.size() * sizeof(DiskSprite), m_big.data());
            gl.UseProgram(quadProgram());
            gl.BindVertexArray(m_quad_vao);
            gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(m_big.size()));
        }
        if (!m_lines.empty()) {
            upload(gl, GL_ARRAY_BUFFER, m_line_buffer, m_lines.size() * sizeof(Vertex2), m_lines.data());
            const GLuint lines = lineProgram();
            gl.UseProgram(lines);
            gl.BindVertexArray(m_line_vao);
            // In this order: the grid under the walls and obstacles, the annotations on top.
            const struct {
                std::size_t begin, end;
                Rgba8 colour;
                GLenum mode;
            } groups[] = {{0, m_line_begin, m_colormap.palette().grid, GL_LINES},
                          {m_line_begin, m_contact_begin, m_colormap.palette().line, GL_TRIANGLES},
                          {m_contact_begin, m_attractor_begin, m_colormap.palette().contact, GL_LINES},
                          {m_attractor_begin, m_lines.size(), m_colormap.palette().attractor, GL_LINES}};
            for (const auto& g : groups) {
                if (g.end <= g.begin) continue;
                colour(lines, "u_colour", g.colour);
                const bool clip = g.mode == GL_TRIANGLES; // see render/line_layout.hpp, step 3
                if (clip) {
                    gl.Enable(GL_SCISSOR_TEST);
                    gl.Scissor(m_mapping.x0, m_mapping.y0, m_mapping.x1 - m_mapping.x0, m_mapping.y1 - m_mapping.y0);
                }
                gl.DrawArrays(g.mode, static_cast<GLint>(g.begin), static_cast<GLsizei>(g.end - g.begin));
                if (clip) gl.Disable(GL_SCISSOR_TEST);
            }
        }
        gl.ReadPixels(0, 0, m_options.width, m_options.height, GL_RGBA, GL_UNSIGNED_BYTE, out.rgba.data());
        gl.check("drawing a frame");
    }

    RenderOptions m_options;
    RenderSubject m_subject;
    FrameMapping m_mapping;
    const Colormap& m_colormap;
    DiskMethod m_method = DiskMethod::Points;
    float m_r_cut = 1.0f;
    float m_max_point_radius = 0.5f;
    std::size_t m_max_texels = 0;
    std::string m_description;
    RenderTimes m_times;

    std::unique_ptr<GlContext> m_context;
    GlFunctions m_gl;
    GLuint m_framebuffer = 0, m_colour_buffer = 0;
    std::vector<GLuint> m_programs;
    GLuint m_point_program = 0, m_quad_program = 0, m_binned_program = 0, m_line_program = 0;
    GLuint m_sprite_buffer = 0, m_big_buffer = 0, m_line_buffer = 0;
    GLuint m_point_vao = 0, m_quad_vao = 0, m_line_vao = 0, m_empty_vao = 0;
    GLuint m_texel_buffers[2] = {0, 0}, m_textures[2] = {0, 0};

    // Per-frame scratch, kept to avoid reallocating.
    std::vector<DiskSprite> m_sprites, m_sorted, m_big;
    std::vector<std::uint32_t> m_scratch;
    BinnedDisks m_binned;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> m_pairs;
    /// Per disk, id order: its colour (packColour) unless colours follow speed (then empty).
    std::vector<std::uint32_t> m_colours;
    LegendContent m_legend;
    LegendLayout m_legend_layout;
    /// Made at creation: grid lines [0, m_line_begin), then the subject's line triangles.
    std::vector<Vertex2> m_static_lines, m_lines;
    std::size_t m_line_begin = 0, m_contact_begin = 0, m_attractor_begin = 0;
};

} // namespace
} // namespace detail

std::unique_ptr<FrameRenderer> FrameRenderer::create(const RenderOptions& options, RenderSubject subject) {
    if (options.width < 1 || options.height < 1 || options.width > 16384 || options.height > 16384)
        throw ConfigError("render: width and height must be 1…16384, got " + std::to_string(options.width) + " x " +
                          std::to_string(options.height));
    if (!std::isfinite(options.max_speed) || options.max_speed <= 0.0)
        throw ConfigError("render: max_speed must be a number > 0");
    if (!std::isfinite(options.max_force) || options.max_force <= 0.0)
        throw ConfigError("render: max_force must be a number > 0");
    if (!std::isfinite(options.max_spin) || options.max_spin <= 0.0)
        throw ConfigError("render: max_spin must be a number > 0");
    if (options.color_by == ColorBy::Group && subject.group.size() != subject.radius.size())
        throw ConfigError("render: color_by = group needs the group of every disk, got " + std::to_string(subject.group.size()) +
                          " for " + std::to_string(subject.radius.size()));
    static_cast<void>(Colormap::byName(options.colormap)); // throws for an unknown name
    for (double r : subject.radius)
        if (!std::isfinite(r) || r < 0.0) throw ConfigError("render: every radius must be a finite number >= 0");
    if (!std::isfinite(options.line_width) || (options.line_width != 0.0 && options.line_width < 1.0))
        throw ConfigError("render: line_width must be >= 1 px (or 0 for automatic)");
    for (const auto& line : subject.lines)
        for (double v : line)
            if (!std::isfinite(v)) throw ConfigError("render: every line's end points must be finite numbers");
    return std::make_unique<detail::GlFrameRenderer>(options, std::move(subject));
}

} // namespace particles
