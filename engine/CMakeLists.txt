# r3m::engine: everything the CLI and the viewer share. No OpenGL, no UI.
# Each module lists its own sources in <module>/sources.cmake (R3M_ENGINE_SOURCES).
set(R3M_ENGINE_MODULES "core;mesh;render;clip;nsf;remesh;guidance;eval;stylize" CACHE STRING
    "Engine modules to build (a module without sources.cmake is skipped)")
# stylize's ablation needs eval; a build folder configured before eval existed keeps the old list.
if("stylize" IN_LIST R3M_ENGINE_MODULES AND NOT "eval" IN_LIST R3M_ENGINE_MODULES)
  list(APPEND R3M_ENGINE_MODULES eval)
endif()
set(R3M_ENGINE_SOURCES "")
set(R3M_ENGINE_INCLUDE_DIRS "")
foreach(module IN LISTS R3M_ENGINE_MODULES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake")
    include("${module}/sources.cmake")
    list(APPEND R3M_ENGINE_INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/include")
  endif()
endforeach()

add_library(r3m_engine STATIC ${R3M_ENGINE_SOURCES})
add_library(r3m::engine ALIAS r3m_engine)
r3m_target_defaults(r3m_engine)
target_include_directories(r3m_engine PUBLIC ${R3M_ENGINE_INCLUDE_DIRS})
target_link_libraries(r3m_engine
  PUBLIC OpenMeshCore OpenMeshTools ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB PkgConfig::STB PkgConfig::PCRE2 CURL::libcurl fmt::fmt nanoflann::nanoflann GIF::GIF TinyGLTF::TinyGLTF)
set_target_properties(r3m_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
