# r3m::engine: everything the CLI and the viewer share. No OpenGL, no UI.
# One static library per module, r3m_<module>, linked to the modules its
# layer may use and no others (docs/architecture.md):
#   core <- mesh, render, clip, nsf <- remesh, guidance, eval <- stylize
# A module's include/ is public and its src/ private, so a module that
# includes a header of one it may not use does not compile. Each module
# lists its own sources in <module>/sources.cmake (R3M_MODULE_SOURCES).
set(R3M_ENGINE_MODULES "core;mesh;render;clip;nsf;remesh;guidance;eval;stylize" CACHE STRING
    "Engine modules to build (a module without sources.cmake is skipped)")
set(r3m_uses_core "")
set(r3m_uses_mesh core)
set(r3m_uses_render core)
set(r3m_uses_clip core)
set(r3m_uses_nsf core)
set(r3m_uses_remesh core mesh)
set(r3m_uses_guidance core mesh render clip)
set(r3m_uses_eval core mesh render clip)
set(r3m_uses_stylize core mesh render clip nsf remesh guidance eval)

# at::parallel_for is a header template: compiled without -fopenmp it runs
# every range on the calling thread, so the rasterizer, antialiasing,
# interpolation, shading and QuickGELU kernels ran serial on any thread
# count. libtorch runs on GCC's libgomp; -fopenmp links the same runtime.
# Off for clang builds (its -fopenmp means libomp, a second runtime) and
# for TSan (libgomp is not instrumented: its barriers are invisible to it).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT R3M_SANITIZE MATCHES "thread")
  set(R3M_OPENMP_DEFAULT ON)
else()
  set(R3M_OPENMP_DEFAULT OFF)
endif()
option(R3M_OPENMP "Build the engine's parallel kernels with OpenMP (libgomp, as libtorch)" ${R3M_OPENMP_DEFAULT})
if(R3M_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()

set(R3M_ENGINE_TARGETS "")
foreach(module IN LISTS R3M_ENGINE_MODULES)
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake")
    continue()
  endif()
  set(R3M_MODULE_SOURCES "")
  include("${module}/sources.cmake")
  set(target r3m_${module})
  add_library(${target} STATIC ${R3M_MODULE_SOURCES})
  r3m_target_defaults(${target})
  target_include_directories(${target} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/${module}/include"
                                       PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/${module}/src")
  foreach(used IN LISTS r3m_uses_${module})
    if(NOT used IN_LIST R3M_ENGINE_MODULES)
      message(FATAL_ERROR "engine module '${module}' uses '${used}': add it to R3M_ENGINE_MODULES")
    endif()
    target_link_libraries(${target} PUBLIC r3m_${used})
  endforeach()
  target_link_libraries(${target}
    PUBLIC OpenMeshCore OpenMeshTools ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json
    PRIVATE ZLIB::ZLIB PkgConfig::STB PkgConfig::PCRE2 CURL::libcurl fmt::fmt nanoflann::nanoflann GIF::GIF
            TinyGLTF::TinyGLTF)
  if(R3M_OPENMP)
    target_link_libraries(${target} PUBLIC OpenMP::OpenMP_CXX)
  endif()
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  list(APPEND R3M_ENGINE_TARGETS ${target})
endforeach()

add_library(r3m_engine INTERFACE)
add_library(r3m::engine ALIAS r3m_engine)
target_link_libraries(r3m_engine INTERFACE ${R3M_ENGINE_TARGETS})
