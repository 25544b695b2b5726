r3m_add_test_suite(r3m_clip_tests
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
target_link_libraries(r3m_clip_tests PRIVATE PkgConfig::STB)
r3m_add_benchmark(r3m_bench_clip bench_clip.cpp)
r3m_add_benchmark(r3m_bench_weights bench_weights.cpp format_writers.cpp)
# test_formats.cpp compares with torch::jit::load and walks its Module
# attributes; UBSan's vptr check there needs typeinfo that libtorch does not
# export (c10::DynamicType: an undefined reference at link time).
if(R3M_SANITIZE MATCHES "undefined")
  set_property(SOURCE test_formats.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
