# Viewer tests: OpenGL renders through OSMesa checked by pixel statistics,
# the frame loop over a live Session, and the real window under Xvfb.
include(${CMAKE_CURRENT_SOURCE_DIR}/gl.cmake)

# The app layer: actions, settings, undo, the frame loop over a live Session
# (offscreen), and textr3mesh itself (--screenshot; --window-screenshot under Xvfb).
if(TARGET textr3mesh)
  r3m_add_test_suite(r3m_viewer_app_tests test_app_state.cpp test_frame_loop.cpp test_viewer_tools.cpp)
  target_link_libraries(r3m_viewer_app_tests PRIVATE r3m_viewer GIF::GIF PkgConfig::STB)
  r3m_add_test_suite(r3m_viewer_cli_tests test_viewer_cli.cpp)
  target_compile_definitions(r3m_viewer_cli_tests PRIVATE R3M_CLI="$<TARGET_FILE:textr3mesh>")
  target_link_libraries(r3m_viewer_cli_tests PRIVATE r3m_viewer_gl PkgConfig::STB)
  add_dependencies(r3m_viewer_cli_tests textr3mesh)
endif()

if(TARGET textr3mesh)
  r3m_add_benchmark(r3m_bench_viewer_frame bench_frame.cpp)
  if(TARGET r3m_bench_viewer_frame)
    target_link_libraries(r3m_bench_viewer_frame PRIVATE r3m_viewer)
    target_compile_definitions(r3m_bench_viewer_frame PRIVATE R3M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
