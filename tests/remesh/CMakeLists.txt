# Remesh module: density field, E_a, split / collapse / flip passes.
r3m_add_test_suite(r3m_remesh_tests
  test_density.cpp
  test_density_energy.cpp
  test_remesh_ops.cpp
  test_remesh_properties.cpp
  test_sizing.cpp
  test_remesh_state.cpp
  test_continuation.cpp
  remesh_test_util.cpp)
if(R3M_BUILD_BENCHMARKS)
  r3m_add_benchmark(r3m_bench_remesh bench_remesh.cpp remesh_test_util.cpp)
endif()
