r3m_add_test_suite(r3m_tests_mesh
  test_shared_meshes.cpp
  test_bad_inputs.cpp
  test_repairs.cpp
  test_io_roundtrip.cpp
  test_primitives.cpp
  test_tensors.cpp)
r3m_add_benchmark(r3m_bench_mesh bench_mesh.cpp)
