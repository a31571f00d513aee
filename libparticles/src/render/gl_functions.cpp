#include "render/gl_functions.hpp"

#include <cstdio>

#include "particles/errors.hpp"

namespace particles::detail {

void GlFunctions::load(const GlContext& context) {
#define PARTICLES_GL_LOAD(type, name)                                                            \
    name = reinterpret_cast<type>(context.procAddress("gl" #name));                             \
    if (name == nullptr)                                                                         \
        throw IoError("the OpenGL provider (" + context.provider() + ") lacks gl" #name);
    PARTICLES_GL_FUNCTIONS(PARTICLES_GL_LOAD)
#undef PARTICLES_GL_LOAD
}

void GlFunctions::check(const std::string& what) const {
    const GLenum error = GetError();
    if (error == GL_NO_ERROR) return;
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(error));
    while (GetError() != GL_NO_ERROR) {
    }
    throw IoError(std::string("OpenGL error ") + code + " while " + what);
}

} // namespace particles::detail
