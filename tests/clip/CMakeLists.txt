r3m_add_test_suite(r3m_tests_clip
  test_tokenizer.cpp
  test_golden.cpp
  test_formats.cpp
  test_bad_files.cpp
  test_hostile_files.cpp
  test_gradient.cpp
  test_preprocess.cpp
  test_fetch.cpp
  test_hparams.cpp
  format_writers.cpp)
target_link_libraries(r3m_tests_clip PRIVATE PkgConfig::STB)
r3m_add_benchmark(r3m_bench_clip bench_clip.cpp)
r3m_add_benchmark(r3m_bench_weights bench_weights.cpp format_writers.cpp)
