if(TARGET textr3mesh-cli)
  r3m_add_test_suite(r3m_tests_cli test_cli_info.cpp test_cli_help.cpp test_cli_stylize.cpp test_cli_ablate.cpp
                     test_cli_mesh_corpus.cpp test_cli_batch.cpp)
  target_compile_definitions(r3m_tests_cli PRIVATE R3M_CLI="$<TARGET_FILE:textr3mesh-cli>")
  add_dependencies(r3m_tests_cli textr3mesh-cli)
endif()
