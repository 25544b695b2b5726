# r3m::engine: everything the CLI and the viewer share. No OpenGL, no UI.
# Each module lists its own sources in <module>/sources.cmake (R3M_ENGINE_SOURCES).
set(R3M_ENGINE_MODULES "core;mesh;render;clip;nsf;remesh;guidance;eval;stylize" CACHE STRING
    "Engine modules to build (a module without sources.cmake is skipped)")
# stylize's run score (MES) needs eval; a build folder configured before eval existed keeps the old list.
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
  target_link_libraries(r3m_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
