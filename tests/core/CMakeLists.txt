r3m_add_test_suite(r3m_tests_core test_runtime.cpp test_zip_check.cpp test_atomic_file.cpp)
if(TARGET r3m_tests_core)
  target_link_libraries(r3m_tests_core PRIVATE ZLIB::ZLIB)
endif()
