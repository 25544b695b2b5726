list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/coarsen.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/mesh_compare.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/mes.cpp)
