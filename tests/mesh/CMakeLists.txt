r3m_add_test_suite(r3m_tests_mesh
  test_shared_meshes.cpp
  test_bad_inputs.cpp
  test_repairs.cpp
  test_io_roundtrip.cpp
  test_primitives.cpp
  test_tensors.cpp
  test_mesh_corpus.cpp)
r3m_add_benchmark(r3m_bench_mesh bench_mesh.cpp)
if(TARGET r3m_bench_mesh)
  find_package(tinyobjloader REQUIRED)  # the same-run baseline of the OBJ reader
  target_link_libraries(r3m_bench_mesh PRIVATE tinyobjloader::tinyobjloader)
endif()

# libFuzzer harness over the strict readers alone (no libtorch): configure
# with CMAKE_CXX_COMPILER=clang++ and -DR3M_BUILD_FUZZERS=ON, then run e.g.
#   r3m_fuzz_mesh -max_total_time=60 -timeout=2 -rss_limit_mb=1024 CORPUS tests/data/mesh_*
option(R3M_BUILD_FUZZERS "Build the libFuzzer harnesses (clang only)" OFF)
if(R3M_BUILD_FUZZERS AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(_readers ${PROJECT_SOURCE_DIR}/engine/mesh/src)
  add_executable(r3m_fuzz_mesh fuzz_mesh_readers.cpp ${_readers}/read_context.cpp ${_readers}/text_scan.cpp
                               ${_readers}/read_obj.cpp ${_readers}/read_ply.cpp ${_readers}/read_off.cpp
                               ${_readers}/read_stl.cpp)
  target_include_directories(r3m_fuzz_mesh PRIVATE ${PROJECT_SOURCE_DIR}/engine/mesh/include
                                                   ${PROJECT_SOURCE_DIR}/engine/core/include)
  target_compile_features(r3m_fuzz_mesh PRIVATE cxx_std_17)
  target_compile_options(r3m_fuzz_mesh PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(r3m_fuzz_mesh PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(r3m_fuzz_mesh PRIVATE OpenMeshCore)
endif()
