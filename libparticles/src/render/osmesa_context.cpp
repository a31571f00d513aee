// The OSMesa provider of GlContext (see gl_context.hpp).
//
// OSMesa renders into a buffer the caller owns; since the renderer draws into its own framebuffer
// object, the buffer given to OSMesaMakeCurrent is a single pixel that nothing ever reads.

#include <GL/osmesa.h>

#include <array>

#include "particles/errors.hpp"
#include "render/gl_context.hpp"

namespace particles::detail {
namespace {

class OsmesaContext final : public GlContext {
public:
    OsmesaContext() {
        // No depth, stencil or accumulation buffer: disks are drawn in painter's order and the
        // renderer's framebuffer object has a colour attachment only.
        const int attributes[] = {OSMESA_FORMAT,       OSMESA_RGBA,
                                  OSMESA_DEPTH_BITS,   0,
                                  OSMESA_STENCIL_BITS, 0,
                                  OSMESA_ACCUM_BITS,   0,
                                  OSMESA_PROFILE,      OSMESA_CORE_PROFILE,
                                  OSMESA_CONTEXT_MAJOR_VERSION, 3,
                                  OSMESA_CONTEXT_MINOR_VERSION, 3,
                                  0};
        m_context = OSMesaCreateContextAttribs(attributes, nullptr);
        if (m_context == nullptr)
            throw IoError("cannot create an OpenGL 3.3 core-profile context with OSMesa (is libosmesa6 "
                          "Mesa's gallium build? GALLIUM_DRIVER must be llvmpipe or unset)");
        if (!OSMesaMakeCurrent(m_context, m_pixel.data(), GL_UNSIGNED_BYTE, 1, 1)) {
            OSMesaDestroyContext(m_context);
            throw IoError("cannot make the OSMesa context current");
        }
    }
    void makeCurrent() override {
        if (OSMesaGetCurrentContext() != m_context &&
            !OSMesaMakeCurrent(m_context, m_pixel.data(), GL_UNSIGNED_BYTE, 1, 1))
            throw IoError("cannot make the OSMesa context current");
    }
    ~OsmesaContext() override {
        if (OSMesaGetCurrentContext() == m_context) OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
        OSMesaDestroyContext(m_context);
    }
    OsmesaContext(const OsmesaContext&) = delete;
    OsmesaContext& operator=(const OsmesaContext&) = delete;

    void* procAddress(const char* name) const override {
        return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
    }
    std::string provider() const override { return "OSMesa"; }

private:
    OSMesaContext m_context = nullptr;
    std::array<unsigned char, 4> m_pixel{};
};

} // namespace

std::unique_ptr<GlContext> createOsmesaContext() { return std::make_unique<OsmesaContext>(); }

} // namespace particles::detail

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer (the asan preset): OSMesa keeps every framebuffer OSMesaMakeCurrent creates in a
// global list that nothing frees (a few hundred bytes a context). Not ours to fix; suppressed for
// every binary linking particles::render. Weak, so a binary may still define its own list.
extern "C" __attribute__((weak)) const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
#endif
