# What both executables share outside the engine: the --version text and
# where the installed data lives.
set(r3m_version_cpp "${CMAKE_CURRENT_BINARY_DIR}/version.cpp")
add_custom_target(r3m_version_stamp
  COMMAND ${CMAKE_COMMAND} -DOUT=${r3m_version_cpp} -DVERSION=${PROJECT_VERSION} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version_stamp.cmake
  BYPRODUCTS ${r3m_version_cpp}
  VERBATIM)
add_library(r3m_app_common STATIC data_dir.cpp ${r3m_version_cpp})
add_dependencies(r3m_app_common r3m_version_stamp)
r3m_target_defaults(r3m_app_common)
target_include_directories(r3m_app_common PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(r3m_app_common PRIVATE R3M_BUILD_DIR="${PROJECT_BINARY_DIR}"
                                                  R3M_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(r3m_app_common PUBLIC r3m::engine)
