# One GoogleTest executable per engine module, one for the CLI; benchmarks
# are separate programs (a test never times anything).
include(GoogleTest)
# The fixtures (meshes with LICENSE.text2mesh, the tiny CLIP with its goldens
# and LICENSE.clip) are in tests/data/shared: every checkout tests the same
# files, nothing outside the repository (override with -DR3M_SHARED_DATA=...).
set(R3M_SHARED_DATA "${PROJECT_SOURCE_DIR}/tests/data/shared" CACHE PATH "Read-only test fixtures (meshes, tiny CLIP)")

# The in-repository fixtures are exactly their manifest; the folder the tests
# read (R3M_SHARED_DATA) holds the same bytes for every listed file.
set(r3m_manifest "${PROJECT_SOURCE_DIR}/tests/data/shared/MANIFEST.sha256")
add_test(NAME fixtures.manifest_in_repo
         COMMAND ${CMAKE_COMMAND} -DMANIFEST=${r3m_manifest} -DDATA=${PROJECT_SOURCE_DIR}/tests/data/shared
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fixture_manifest.cmake)
add_test(NAME fixtures.manifest_test_data
         COMMAND ${CMAKE_COMMAND} -DMANIFEST=${r3m_manifest} -DDATA=${R3M_SHARED_DATA}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fixture_manifest.cmake)

# cmake --install into a temporary prefix, then the installed binaries run
# with no source tree: tests/install/check_install.sh (CI also runs it on the .deb).
if(R3M_BUILD_APP AND TARGET textr3mesh)
  add_test(NAME install.layout_and_binaries
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR})
endif()

function(r3m_add_test_suite name)
  if(NOT R3M_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${ARGN})
  r3m_target_defaults(${name})
  target_link_libraries(${name} PRIVATE r3m::engine GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE R3M_SHARED_DATA="${R3M_SHARED_DATA}"
                                             R3M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Run folders at the viewer's default output root stay in the build tree, not in $HOME.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES LABELS "${name}"
                       ENVIRONMENT "XDG_DATA_HOME=${PROJECT_BINARY_DIR}/tests/xdg-data")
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

set(R3M_TEST_SUITES ${R3M_ENGINE_MODULES})
if(R3M_BUILD_APP)
  list(APPEND R3M_TEST_SUITES drivers cli viewer)
endif()
foreach(suite ${R3M_TEST_SUITES})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()
