list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/continuation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/density.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/density_energy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/quality.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/remesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/remesh_state.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sizing.cpp)
