r3m_add_test_suite(r3m_core_tests test_runtime.cpp test_zip_check.cpp test_atomic_file.cpp)
if(TARGET r3m_core_tests)
  target_link_libraries(r3m_core_tests PRIVATE ZLIB::ZLIB)
endif()
