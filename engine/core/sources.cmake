list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/atomic_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/memory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/precision.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/runtime.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/zip_check.cpp)
