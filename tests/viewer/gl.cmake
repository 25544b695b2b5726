# r3m_viewer_gl: renders on an OSMesa context checked by pixel statistics.
r3m_add_test_suite(r3m_viewer_gl_tests test_mesh_renderer.cpp)
if(TARGET r3m_viewer_gl_tests)
  target_link_libraries(r3m_viewer_gl_tests PRIVATE r3m_viewer_gl)
  target_compile_definitions(r3m_viewer_gl_tests PRIVATE R3M_RENDER_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/renders")
endif()

r3m_add_benchmark(r3m_bench_viewer bench_viewer.cpp)
if(TARGET r3m_bench_viewer)
  target_link_libraries(r3m_bench_viewer PRIVATE r3m_viewer_gl)
endif()
