r3m_add_test_suite(r3m_stylize_tests test_config.cpp test_config_fields.cpp test_session.cpp test_augment.cpp test_remesh_run.cpp
                   test_checkpoint_faults.cpp test_run_score.cpp test_adaptive_run.cpp test_memory_model.cpp
                   test_run_estimate.cpp)
r3m_add_benchmark(r3m_bench_stylize bench_iteration.cpp bench_augment.cpp bench_config.cpp)
# One memory measurement per process (scripts/measure_memory.sh, test_memory_model.cpp).
if(R3M_BUILD_TESTS)
  add_executable(r3m_measure_memory measure_memory.cpp)
  r3m_target_defaults(r3m_measure_memory)
  target_link_libraries(r3m_measure_memory PRIVATE r3m::engine)
  target_compile_definitions(r3m_measure_memory PRIVATE R3M_SHARED_DATA="${R3M_SHARED_DATA}")
  target_compile_definitions(r3m_stylize_tests PRIVATE R3M_MEASURE_MEMORY="$<TARGET_FILE:r3m_measure_memory>")
  add_dependencies(r3m_stylize_tests r3m_measure_memory)
endif()
