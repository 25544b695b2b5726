# r3m_viewer_gl: the OpenGL layer (function table, OSMesa context, mesh and
# ImGui renderers, colormaps, embedded shaders). No libtorch: only the
# engine's header-only error types are used.
set(R3M_SHADER_DIR "${PROJECT_SOURCE_DIR}/shaders")
file(GLOB R3M_SHADER_FILES CONFIGURE_DEPENDS "${R3M_SHADER_DIR}/*.vert" "${R3M_SHADER_DIR}/*.geom"
     "${R3M_SHADER_DIR}/*.frag")
set(R3M_EMBEDDED_SHADERS "${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp")

# Regenerated at build time whenever a shader (or the script) changes.
add_custom_command(
  OUTPUT "${R3M_EMBEDDED_SHADERS}"
  COMMAND ${CMAKE_COMMAND} "-DSHADER_DIR=${R3M_SHADER_DIR}" "-DOUTPUT=${R3M_EMBEDDED_SHADERS}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/../embed_shaders.cmake"
  DEPENDS ${R3M_SHADER_FILES} "${CMAKE_CURRENT_SOURCE_DIR}/../embed_shaders.cmake"
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

add_library(r3m_viewer_gl STATIC
  gl_api.cpp
  offscreen_context.cpp
  colormap.cpp
  shader_sources.cpp
  mesh_renderer.cpp
  layer_cache.cpp
  imgui_renderer.cpp
  "${R3M_EMBEDDED_SHADERS}")
r3m_target_defaults(r3m_viewer_gl)
target_include_directories(r3m_viewer_gl PUBLIC
  "${CMAKE_CURRENT_SOURCE_DIR}/.."
  "${PROJECT_SOURCE_DIR}/engine/core/include")
target_link_libraries(r3m_viewer_gl PUBLIC PkgConfig::IMGUI PkgConfig::OSMESA glm::glm)
