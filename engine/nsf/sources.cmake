list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/style_field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/displacement.cpp)
