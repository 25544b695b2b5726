list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/augment.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/clip_guidance.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/target_guidance.cpp)
