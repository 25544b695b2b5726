# One GoogleTest executable per engine module, one for the CLI; benchmarks
# are separate programs (a test never times anything).
include(GoogleTest)
set(R3M_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared read-only test data")

function(r3m_add_test_suite name)
  if(NOT R3M_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${ARGN})
  r3m_target_defaults(${name})
  target_link_libraries(${name} PRIVATE r3m::engine GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE R3M_SHARED_DATA="${R3M_SHARED_DATA}"
                                             R3M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES LABELS "${name}")
endfunction()

function(r3m_add_benchmark name)
  if(NOT R3M_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${name} ${ARGN})
  r3m_target_defaults(${name})
  target_link_libraries(${name} PRIVATE r3m::engine benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE R3M_SHARED_DATA="${R3M_SHARED_DATA}")
endfunction()

foreach(suite ${R3M_ENGINE_MODULES} cli)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()
