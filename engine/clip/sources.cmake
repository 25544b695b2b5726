list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/tokenizer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/unicode_text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/pickle_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/torch_zip.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/weights.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/weights_torchscript.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/safetensors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/fused_ops.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/preprocess.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/clip.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sha256.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/fetch.cpp)
# The fused loops vectorize only when GCC may if-convert float compares
# (no FP-exception semantics are relied on anywhere in the engine).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/fused_ops.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# target_clones' resolvers run while the dynamic loader relocates, before
# ThreadSanitizer's runtime exists (a segfault at start-up); these loops
# share no state across threads.
if(R3M_SANITIZE MATCHES "thread")
  set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/src/fused_ops.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=thread)
endif()
