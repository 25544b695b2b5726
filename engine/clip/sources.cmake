list(APPEND R3M_ENGINE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/tokenizer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/unicode_text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/pickle_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/weights.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/weights_torchscript.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/safetensors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/preprocess.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/clip.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sha256.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/fetch.cpp)
