r3m_add_test_suite(r3m_mesh_tests
  test_shared_meshes.cpp
  test_bad_inputs.cpp
  test_repairs.cpp
  test_io_roundtrip.cpp
  test_primitives.cpp
  test_tensors.cpp
  test_mesh_corpus.cpp
  test_gltf.cpp
  test_texture_bake.cpp)
if(TARGET r3m_mesh_tests)
  target_link_libraries(r3m_mesh_tests PRIVATE TinyGLTF::TinyGLTF)  # the .glb tests read back with tinygltf too
endif()
r3m_add_benchmark(r3m_bench_mesh bench_mesh.cpp)
if(TARGET r3m_bench_mesh)
  find_package(tinyobjloader REQUIRED)  # only the same-run baseline of the OBJ reader links it ("2rc10": no version)
  target_link_libraries(r3m_bench_mesh PRIVATE tinyobjloader::tinyobjloader)
endif()

