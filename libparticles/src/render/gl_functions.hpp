#pragma once
/// Internal to particles::render: the GL 3.3 core entry points the renderer uses, looked up once
/// through GlContext::procAddress() (no GL library is linked; see gl_context.hpp).

#include <GL/glcorearb.h>

#include <string>

#include "render/gl_context.hpp"

namespace particles::detail {

// X(type, name): the function glName has type `type` and is the member `name`.
#define PARTICLES_GL_FUNCTIONS(X)                                               \
    X(PFNGLGETSTRINGPROC, GetString)                                            \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                        \
    X(PFNGLGETFLOATVPROC, GetFloatv)                                            \
    X(PFNGLGETERRORPROC, GetError)                                              \
    X(PFNGLVIEWPORTPROC, Viewport)                                              \
    X(PFNGLSCISSORPROC, Scissor)                                                \
    X(PFNGLENABLEPROC, Enable)                                                  \
    X(PFNGLDISABLEPROC, Disable)                                                \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                          \
    X(PFNGLCLEARPROC, Clear)                                                    \
    X(PFNGLFINISHPROC, Finish)                                                  \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                          \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                        \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                          \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                  \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                              \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                        \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                              \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                        \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                \
    X(PFNGLCREATESHADERPROC, CreateShader)                                      \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                      \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                    \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                        \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                              \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                      \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                    \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                      \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                        \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                      \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                            \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                    \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                          \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                          \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                            \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                            \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                            \
    X(PFNGLUNIFORM2IPROC, Uniform2i)                                            \
    X(PFNGLUNIFORM4IPROC, Uniform4i)                                            \
    X(PFNGLUNIFORM4FPROC, Uniform4f)                                            \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                          \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                          \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                    \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                          \
    X(PFNGLBUFFERDATAPROC, BufferData)                                          \
    X(PFNGLMAPBUFFERRANGEPROC, MapBufferRange)                                  \
    X(PFNGLUNMAPBUFFERPROC, UnmapBuffer)                                        \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                        \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                \
    X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                        \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                          \
    X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)                        \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                        \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                  \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                        \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                    \
    X(PFNGLTEXBUFFERPROC, TexBuffer)

struct GlFunctions {
#define PARTICLES_GL_MEMBER(type, name) type name = nullptr;
    PARTICLES_GL_FUNCTIONS(PARTICLES_GL_MEMBER)
#undef PARTICLES_GL_MEMBER

    /// Looks every entry point up; throws IoError naming the first one missing.
    void load(const GlContext& context);
    /// Throws IoError("OpenGL error 0x… while <what>") if GL recorded an error.
    void check(const std::string& what) const;
};

} // namespace particles::detail
