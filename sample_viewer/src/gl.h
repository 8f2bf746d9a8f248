// animz-view: the OpenGL 3.3 core functions the viewer (and its Dear ImGui backend) calls, as pointers loaded
// from whichever context is current. Why pointers and not prototypes: one binary serves a GLFW window (GLX,
// through libGL, which GLFW loads itself) and an OSMesa offscreen context (libOSMesa). Linking both GL
// libraries makes every prototype resolve to whichever comes first, so calls land in the wrong library; a
// pointer table filled from the current context's own GetProcAddress works with any driver.
//
// The pointers carry the GL names inside namespace animz::gl, so code reads like plain GL after a
// `using namespace animz::gl;`. Never include <GL/gl.h> (or osmesa.h) in the same translation unit.
#pragma once

#include <GL/glcorearb.h>  // types, enums and PFN typedefs; no prototypes without GL_GLEXT_PROTOTYPES

// X(type, name) for every function used. Keep it sorted; add to it when a new call appears.
#define ANIMZ_GL_FUNCTIONS(X)                                             \
  X(PFNGLACTIVETEXTUREPROC, glActiveTexture)                              \
  X(PFNGLATTACHSHADERPROC, glAttachShader)                                \
  X(PFNGLBINDBUFFERPROC, glBindBuffer)                                    \
  X(PFNGLBINDFRAMEBUFFERPROC, glBindFramebuffer)                          \
  X(PFNGLBINDRENDERBUFFERPROC, glBindRenderbuffer)                        \
  X(PFNGLBINDSAMPLERPROC, glBindSampler)                                  \
  X(PFNGLBINDTEXTUREPROC, glBindTexture)                                  \
  X(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray)                          \
  X(PFNGLBLENDEQUATIONPROC, glBlendEquation)                              \
  X(PFNGLBLENDEQUATIONSEPARATEPROC, glBlendEquationSeparate)              \
  X(PFNGLBLENDFUNCPROC, glBlendFunc)                                      \
  X(PFNGLBLENDFUNCSEPARATEPROC, glBlendFuncSeparate)                      \
  X(PFNGLBLITFRAMEBUFFERPROC, glBlitFramebuffer)                          \
  X(PFNGLBUFFERDATAPROC, glBufferData)                                    \
  X(PFNGLBUFFERSUBDATAPROC, glBufferSubData)                              \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, glCheckFramebufferStatus)            \
  X(PFNGLCLEARPROC, glClear)                                              \
  X(PFNGLCLEARCOLORPROC, glClearColor)                                    \
  X(PFNGLCOMPILESHADERPROC, glCompileShader)                              \
  X(PFNGLCREATEPROGRAMPROC, glCreateProgram)                              \
  X(PFNGLCREATESHADERPROC, glCreateShader)                                \
  X(PFNGLCULLFACEPROC, glCullFace)                                        \
  X(PFNGLDELETEBUFFERSPROC, glDeleteBuffers)                              \
  X(PFNGLDELETEFRAMEBUFFERSPROC, glDeleteFramebuffers)                    \
  X(PFNGLDELETEPROGRAMPROC, glDeleteProgram)                              \
  X(PFNGLDELETERENDERBUFFERSPROC, glDeleteRenderbuffers)                  \
  X(PFNGLDELETESHADERPROC, glDeleteShader)                                \
  X(PFNGLDELETETEXTURESPROC, glDeleteTextures)                            \
  X(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays)                    \
  X(PFNGLDEPTHFUNCPROC, glDepthFunc)                                      \
  X(PFNGLDEPTHMASKPROC, glDepthMask)                                      \
  X(PFNGLDETACHSHADERPROC, glDetachShader)                                \
  X(PFNGLDISABLEPROC, glDisable)                                          \
  X(PFNGLDRAWARRAYSPROC, glDrawArrays)                                    \
  X(PFNGLDRAWBUFFERPROC, glDrawBuffer)                                    \
  X(PFNGLDRAWELEMENTSPROC, glDrawElements)                                \
  X(PFNGLDRAWELEMENTSBASEVERTEXPROC, glDrawElementsBaseVertex)            \
  X(PFNGLENABLEPROC, glEnable)                                            \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray)          \
  X(PFNGLFINISHPROC, glFinish)                                            \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, glFramebufferRenderbuffer)          \
  X(PFNGLGENBUFFERSPROC, glGenBuffers)                                    \
  X(PFNGLGENFRAMEBUFFERSPROC, glGenFramebuffers)                          \
  X(PFNGLGENRENDERBUFFERSPROC, glGenRenderbuffers)                        \
  X(PFNGLGENTEXTURESPROC, glGenTextures)                                  \
  X(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays)                          \
  X(PFNGLGETATTRIBLOCATIONPROC, glGetAttribLocation)                      \
  X(PFNGLGETERRORPROC, glGetError)                                        \
  X(PFNGLGETINTEGERVPROC, glGetIntegerv)                                  \
  X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)                      \
  X(PFNGLGETPROGRAMIVPROC, glGetProgramiv)                                \
  X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)                        \
  X(PFNGLGETSHADERIVPROC, glGetShaderiv)                                  \
  X(PFNGLGETSTRINGPROC, glGetString)                                      \
  X(PFNGLGETSTRINGIPROC, glGetStringi)                                    \
  X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)                    \
  X(PFNGLISENABLEDPROC, glIsEnabled)                                      \
  X(PFNGLISPROGRAMPROC, glIsProgram)                                      \
  X(PFNGLLINKPROGRAMPROC, glLinkProgram)                                  \
  X(PFNGLPIXELSTOREIPROC, glPixelStorei)                                  \
  X(PFNGLPOLYGONMODEPROC, glPolygonMode)                                  \
  X(PFNGLPOLYGONOFFSETPROC, glPolygonOffset)                              \
  X(PFNGLREADBUFFERPROC, glReadBuffer)                                    \
  X(PFNGLREADPIXELSPROC, glReadPixels)                                    \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, glRenderbufferStorageMultisample) \
  X(PFNGLSCISSORPROC, glScissor)                                          \
  X(PFNGLSHADERSOURCEPROC, glShaderSource)                                \
  X(PFNGLTEXIMAGE2DPROC, glTexImage2D)                                    \
  X(PFNGLTEXPARAMETERIPROC, glTexParameteri)                              \
  X(PFNGLTEXSUBIMAGE2DPROC, glTexSubImage2D)                              \
  X(PFNGLUNIFORM1FPROC, glUniform1f)                                      \
  X(PFNGLUNIFORM1IPROC, glUniform1i)                                      \
  X(PFNGLUNIFORM3FVPROC, glUniform3fv)                                    \
  X(PFNGLUNIFORM4FVPROC, glUniform4fv)                                    \
  X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv)                        \
  X(PFNGLUSEPROGRAMPROC, glUseProgram)                                    \
  X(PFNGLVERTEXATTRIBIPOINTERPROC, glVertexAttribIPointer)                \
  X(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer)                  \
  X(PFNGLVIEWPORTPROC, glViewport)

namespace animz::gl {

#define ANIMZ_GL_DECLARE(type, name) extern type name;
ANIMZ_GL_FUNCTIONS(ANIMZ_GL_DECLARE)
#undef ANIMZ_GL_DECLARE

using Proc = void (*)();
using GetProc = Proc (*)(const char* name);

// Fills every pointer from get_proc (glfwGetProcAddress, OSMesaGetProcAddress). Call with the context current.
// Returns the name of the first function the context lacks, or nullptr when all are there.
const char* load(GetProc get_proc);

}  // namespace animz::gl
