# The viewer in three layers: r3m_viewer_gl (OpenGL renderers, OSMesa context;
# no libtorch), r3m_viewer (app state, panels, frame loop over a Session) and
# the textr3mesh executable. Only OSMesa is linked: GLFW loads libGL itself
# and every gl* call goes through GlApi (see gl/gl_api.h).
add_subdirectory(gl)

# App state, actions, panels and the frame loop (no platform code): what the
# tests drive with an offscreen context.
add_library(r3m_viewer STATIC
  orbit_camera.cpp
  log_buffer.cpp
  undo_stack.cpp
  settings.cpp
  model_download.cpp
  turntable_export.cpp
  document.cpp
  run_controller.cpp
  actions.cpp
  pick.cpp
  panels/control_panels.cpp
  panels/view_panels.cpp
  panels/hyperparameters_panel.cpp
  panels/file_browser.cpp
  viewer.cpp
  launch.cpp
  offscreen.cpp
  window.cpp)
r3m_target_defaults(r3m_viewer)
target_include_directories(r3m_viewer PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(r3m_viewer PUBLIC r3m_viewer_gl r3m_app_common r3m::engine glfw nlohmann_json::nlohmann_json)

add_executable(textr3mesh main.cpp)
r3m_target_defaults(textr3mesh)
target_link_libraries(textr3mesh PRIVATE r3m_viewer CLI11::CLI11)
