#include "gl/shader_sources.h"

#include <string>
#include <utility>
#include <vector>

#include "gl/gl_api.h"

namespace r3m::viewer {

namespace detail {
// Defined in the embedded_shaders.cpp that app/viewer/embed_shaders.cmake writes.
extern const std::pair<std::string_view, std::string_view> kEmbeddedShaders[];
extern const std::size_t kEmbeddedShaderCount;
}  // namespace detail

std::string_view shader_source(std::string_view name) {
  for (std::size_t i = 0; i < detail::kEmbeddedShaderCount; ++i)
    if (detail::kEmbeddedShaders[i].first == name) return detail::kEmbeddedShaders[i].second;
  throw GlError("no embedded shader named '" + std::string(name) + "' (shaders/ holds the GLSL sources)");
}

namespace {

std::string shader_log(const GlApi& gl, unsigned shader) {
  GLint length = 0;
  gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 1 ? length : 1), '\0');
  gl.GetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.c_str();  // drop the terminating zero
}

std::string program_log(const GlApi& gl, unsigned program) {
  GLint length = 0;
  gl.GetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 1 ? length : 1), '\0');
  gl.GetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
  return log.c_str();
}

// Info logs end in a newline and may span lines; the error stays one line.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (char& c : text)
    if (c == '\n') c = ' ';
  return text;
}

// The source with `defines` after its #version line (which must stay first);
// #line keeps the driver's line numbers those of the file.
std::string with_defines(std::string_view text, const std::string& defines) {
  if (defines.empty()) return std::string(text);
  const std::size_t eol = text.find('\n');
  if (eol == std::string_view::npos) return std::string(text) + "\n" + defines;
  return std::string(text.substr(0, eol + 1)) + defines + "#line 2\n" + std::string(text.substr(eol + 1));
}

unsigned compile_shader(const GlApi& gl, GLenum stage, std::string_view name, const std::string& defines) {
  const std::string text = with_defines(shader_source(name), defines);
  const unsigned shader = gl.CreateShader(stage);
  if (shader == 0) throw GlError("glCreateShader failed for shader " + std::string(name));
  const GLchar* source = text.data();
  const GLint length = static_cast<GLint>(text.size());
  gl.ShaderSource(shader, 1, &source, &length);
  gl.CompileShader(shader);
  GLint ok = GL_FALSE;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = one_line(shader_log(gl, shader));
    gl.DeleteShader(shader);
    throw GlError("shader " + std::string(name) + " does not compile: " + log);
  }
  return shader;
}

}  // namespace

unsigned build_program(const GlApi& gl, std::string_view vertex, std::string_view fragment, std::string_view geometry) {
  return build_program(gl, ProgramSources{vertex, fragment, geometry});
}

unsigned build_program(const GlApi& gl, const ProgramSources& sources) {
  const auto& [vertex, fragment, geometry, defines] = sources;
  std::vector<unsigned> shaders;
  auto release = [&] {
    for (unsigned shader : shaders) gl.DeleteShader(shader);
  };
  try {
    shaders.push_back(compile_shader(gl, GL_VERTEX_SHADER, vertex, defines));
    if (!geometry.empty()) shaders.push_back(compile_shader(gl, GL_GEOMETRY_SHADER, geometry, defines));
    shaders.push_back(compile_shader(gl, GL_FRAGMENT_SHADER, fragment, defines));
  } catch (...) {
    release();
    throw;
  }
  const unsigned program = gl.CreateProgram();
  for (unsigned shader : shaders) gl.AttachShader(program, shader);
  gl.LinkProgram(program);
  release();  // only flagged while attached: they go with the program
  GLint ok = GL_FALSE;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = one_line(program_log(gl, program));
    gl.DeleteProgram(program);
    std::string names = std::string(vertex) + " + ";
    if (!geometry.empty()) names += std::string(geometry) + " + ";
    throw GlError("program " + names + std::string(fragment) + " does not link: " + log);
  }
  return program;
}

}  // namespace r3m::viewer
