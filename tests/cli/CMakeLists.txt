if(TARGET textr3mesh-cli)
  r3m_add_test_suite(r3m_cli_tests test_cli_info.cpp test_cli_help.cpp test_cli_stylize.cpp test_cli_ablate.cpp
                     test_cli_mesh_corpus.cpp test_cli_evaluate.cpp test_cli_turntable.cpp
                     test_cli_batch.cpp test_cli_remesh.cpp test_cli_memory.cpp)
  target_link_libraries(r3m_cli_tests PRIVATE GIF::GIF)
  target_compile_definitions(r3m_cli_tests PRIVATE R3M_CLI="$<TARGET_FILE:textr3mesh-cli>")
  add_dependencies(r3m_cli_tests textr3mesh-cli)

  # The batch manifest as a Slurm array on a throwaway single-node Slurm
  # (munged, slurmctld, slurmd on localhost, stopped after). The script exits
  # 77 (skipped) where slurm or munge is not installed or it is not root.
  add_test(NAME cli.batch_slurm_array
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm/test_batch_slurm.sh $<TARGET_FILE:textr3mesh-cli>)
  set_tests_properties(cli.batch_slurm_array PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 420 LABELS r3m_cli_tests)
endif()
