# Render suite: kernel, gradient and pipeline tests (quick), the OpenGL
# cross-check (OSMesa, separate executable) and the benchmark program.
if(R3M_BUILD_TESTS)
  r3m_add_test_suite(r3m_render_tests test_camera.cpp test_rasterize.cpp test_gradients.cpp test_render.cpp
                     test_gif.cpp)
  target_link_libraries(r3m_render_tests PRIVATE PkgConfig::STB GIF::GIF)
  if(TARGET textr3mesh-cli)
    add_dependencies(r3m_render_tests textr3mesh-cli)
    target_compile_definitions(r3m_render_tests PRIVATE R3M_CLI_PATH="$<TARGET_FILE:textr3mesh-cli>")
  endif()
  # Linked against OSMesa only: with libGL in the same binary gl* resolves to
  # glvnd and the offscreen render is silently black.
  if(TARGET PkgConfig::OSMESA)
    r3m_add_test_suite(r3m_render_gl_tests test_osmesa_crosscheck.cpp)
    target_link_libraries(r3m_render_gl_tests PRIVATE PkgConfig::OSMESA)
  endif()
endif()
if(R3M_BUILD_BENCHMARKS)
  r3m_add_benchmark(r3m_bench_render bench_render.cpp)
endif()
