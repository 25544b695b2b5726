#pragma once
/// The OpenGL 3.3 core entry points the viewer uses, loaded through the
/// context's own GetProcAddress (glfwGetProcAddress or OSMesaGetProcAddress).
/// Nothing in the viewer calls a gl* symbol directly: a binary that links
/// libGL and libOSMesa resolves those to glvnd and renders black offscreen.
#include <GL/glcorearb.h>

#include <cstdint>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m::viewer {

/// An OpenGL context could not be created or a GL call failed.
class GlError : public Error {
 public:
  using Error::Error;
};

using GlProc = void (*)();
using GetGlProc = GlProc (*)(const char* name);

/// One function pointer per entry point (named without the gl prefix).
struct GlApi {
#define R3M_GL_FUNCTIONS(X)                                      \
  X(PFNGLGETSTRINGPROC, GetString)                               \
  X(PFNGLGETERRORPROC, GetError)                                 \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                           \
  X(PFNGLENABLEPROC, Enable)                                     \
  X(PFNGLDISABLEPROC, Disable)                                   \
  X(PFNGLISENABLEDPROC, IsEnabled)                               \
  X(PFNGLVIEWPORTPROC, Viewport)                                 \
  X(PFNGLSCISSORPROC, Scissor)                                   \
  X(PFNGLCLEARCOLORPROC, ClearColor)                             \
  X(PFNGLCLEARPROC, Clear)                                       \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                               \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)               \
  X(PFNGLBLENDEQUATIONPROC, BlendEquation)                       \
  X(PFNGLDEPTHMASKPROC, DepthMask)                               \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                               \
  X(PFNGLCOLORMASKPROC, ColorMask)                               \
  X(PFNGLCULLFACEPROC, CullFace)                                 \
  X(PFNGLPOLYGONMODEPROC, PolygonMode)                           \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                       \
  X(PFNGLLINEWIDTHPROC, LineWidth)                               \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                           \
  X(PFNGLREADPIXELSPROC, ReadPixels)                             \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                             \
  X(PFNGLFINISHPROC, Finish)                                     \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                             \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                         \
  X(PFNGLDRAWELEMENTSBASEVERTEXPROC, DrawElementsBaseVertex)     \
  X(PFNGLGENTEXTURESPROC, GenTextures)                           \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                     \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                           \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                             \
  X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                       \
  X(PFNGLGETTEXLEVELPARAMETERIVPROC, GetTexLevelParameteriv)     \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                       \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                       \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                             \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                       \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                             \
  X(PFNGLBUFFERDATAPROC, BufferData)                             \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                       \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                   \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)             \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                   \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)   \
  X(PFNGLDISABLEVERTEXATTRIBARRAYPROC, DisableVertexAttribArray) \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)           \
  X(PFNGLVERTEXATTRIB1FPROC, VertexAttrib1f)                     \
  X(PFNGLVERTEXATTRIB3FPROC, VertexAttrib3f)                     \
  X(PFNGLCREATESHADERPROC, CreateShader)                         \
  X(PFNGLDELETESHADERPROC, DeleteShader)                         \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                         \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                       \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                           \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                 \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                       \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                       \
  X(PFNGLATTACHSHADERPROC, AttachShader)                         \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                           \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                         \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)               \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                             \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)             \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                               \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                               \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                               \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                               \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                               \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                 \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                   \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)             \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                   \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)   \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)     \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                   \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                 \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)           \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                 \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)
#define R3M_GL_DECLARE(type, name) type name = nullptr;
  R3M_GL_FUNCTIONS(R3M_GL_DECLARE)
#undef R3M_GL_DECLARE

  /// Loads every entry point; throws GlError naming the first one missing.
  static GlApi load(GetGlProc get_proc);
};

/// A new 2D texture, left bound, with linear filtering and clamped edges
/// (what colormaps, the font atlas and thumbnails all want).
unsigned new_linear_texture(const GlApi& gl);

/// The bound read framebuffer's pixels as RGB8, rows top-down (GL's are
/// bottom-up), width * height * 3 bytes.
std::vector<std::uint8_t> read_pixels_rgb(const GlApi& gl, int width, int height);

}  // namespace r3m::viewer
