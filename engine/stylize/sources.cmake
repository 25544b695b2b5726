list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/history.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/session.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/session_checkpoint.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/checkpoint_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/outputs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/run_log.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/guidance_factory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/memory_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/run_estimate.cpp)
