#pragma once
/// Internal to particles::render: the offscreen OpenGL context, behind the smallest interface the
/// renderer needs, so that another provider can replace OSMesa without touching the renderer.
///
/// Contract
/// - The context is OpenGL 3.3 core (or newer, core profile) and current on the thread that
///   created it for its whole life; the renderer calls GL from that thread only.
/// - The renderer never draws into a default framebuffer: it makes its own framebuffer object.
///   So a context without any surface fits (EGL_KHR_surfaceless_context on EGL_MESA_platform_
///   surfaceless, the route left once Mesa dropped OSMesa after 24.x).
/// - Entry points come from procAddress(); the renderer links no GL library itself.
///
/// Rejected: linking libOSMesa's exported gl* symbols directly (GL_GLEXT_PROTOTYPES). It works
/// with Debian's OSMesa, but ties every call site to one provider; with EGL the functions come
/// from libOpenGL (glvnd) and must be looked up anyway.

#include <memory>
#include <string>

namespace particles::detail {

class GlContext {
public:
    virtual ~GlContext() = default;
    /// Address of a GL entry point ("glDrawArrays"), or nullptr when the provider has none.
    virtual void* procAddress(const char* name) const = 0;
    /// "OSMesa", "EGL surfaceless", …
    virtual std::string provider() const = 0;
    /// Makes this context current on the calling thread again (another one may have been made
    /// current since: several renderers can live in one process).
    virtual void makeCurrent() = 0;
};

/// An OSMesa core-profile 3.3 context (Mesa's llvmpipe on Debian 12). Throws IoError when OSMesa
/// cannot make one (the message says what was asked for).
std::unique_ptr<GlContext> createOsmesaContext();

} // namespace particles::detail
