list(APPEND R3M_ENGINE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/mesh_tensors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/validate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/io_read.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/read_context.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/text_scan.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/read_obj.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/read_ply.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/read_off.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/read_stl.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/corner_merge.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/io_write.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/gltf.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/normalize.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/primitives.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/stats.cpp)
