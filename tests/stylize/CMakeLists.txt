r3m_add_test_suite(r3m_tests_stylize test_config.cpp test_config_fields.cpp test_session.cpp test_augment.cpp test_remesh_run.cpp
                   test_checkpoint_faults.cpp test_run_score.cpp test_adaptive_run.cpp)
r3m_add_benchmark(r3m_bench_stylize bench_iteration.cpp bench_augment.cpp)
