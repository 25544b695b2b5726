# The run drivers the CLI uses (app/drivers): the batch manifest and job
# state, the ablation's names, protocols and table. End-to-end runs of both
# are in tests/cli (test_cli_batch.cpp, test_cli_ablate.cpp).
if(TARGET r3m_run_drivers)
  r3m_add_test_suite(r3m_drivers_tests test_batch_manifest.cpp test_ablation.cpp)
  target_link_libraries(r3m_drivers_tests PRIVATE r3m_run_drivers)
endif()
