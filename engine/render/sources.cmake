list(APPEND R3M_MODULE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/camera.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/views.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/rasterize.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/interpolate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/antialias.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/shading.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/renderer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/image_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/gif.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/turntable.cpp)
