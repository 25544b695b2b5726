# libFuzzer harnesses (clang++ only), one per input surface; scripts/fuzz.sh
# configures build-fuzz, builds them and runs each on a copy of its seeds.
# Every harness states its contract in its header comment; a broken contract
# is std::abort(), which libFuzzer reports as a crash with the input saved.
#
# The code under test is compiled here with coverage instrumentation and
# ASan + UBSan: the libtorch-free harnesses take the few engine sources they
# need, the others link r3m_fuzz_engine, the engine sources that weight,
# checkpoint and config reading reach (the CLIP model, guidance, evaluation
# and the downloader are left out: nothing here calls them).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "R3M_BUILD_FUZZERS needs clang++ (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# OSS-Fuzz's flags: -O1 with line tables, asserts on (they are part of the contract).
set(r3m_fuzz_common -O1 -gline-tables-only -UNDEBUG -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
set(r3m_fuzz_instrument -fsanitize=fuzzer-no-link,address,undefined ${r3m_fuzz_common})
set(R3M_FUZZ_SEEDS "${PROJECT_SOURCE_DIR}/tests/data/fuzz_seeds")

set(r3m_fuzz_sources "")
set(r3m_fuzz_includes "")
set(r3m_fuzz_libs "")
foreach(module IN LISTS R3M_ENGINE_MODULES)
  if(TARGET r3m_${module})
    get_target_property(sources r3m_${module} SOURCES)
    get_target_property(includes r3m_${module} INCLUDE_DIRECTORIES)
    get_target_property(libs r3m_${module} LINK_LIBRARIES)
    list(FILTER libs EXCLUDE REGEX "^r3m_")
    list(APPEND r3m_fuzz_sources ${sources})
    list(APPEND r3m_fuzz_includes ${includes})
    list(APPEND r3m_fuzz_libs ${libs})
  endif()
endforeach()
list(REMOVE_DUPLICATES r3m_fuzz_libs)
list(FILTER r3m_fuzz_sources EXCLUDE REGEX "/clip/src/(model|fused_ops|preprocess|clip|sha256|fetch)\\.cpp$")
list(FILTER r3m_fuzz_sources EXCLUDE REGEX "/(eval|guidance)/src/")
list(FILTER r3m_fuzz_sources EXCLUDE REGEX "/stylize/src/guidance_factory\\.cpp$")
add_library(r3m_fuzz_engine STATIC EXCLUDE_FROM_ALL ${r3m_fuzz_sources})
target_compile_features(r3m_fuzz_engine PUBLIC cxx_std_17)
target_compile_options(r3m_fuzz_engine PRIVATE -Wall -Wextra ${r3m_fuzz_instrument})
target_include_directories(r3m_fuzz_engine PUBLIC ${r3m_fuzz_includes})
target_link_libraries(r3m_fuzz_engine PUBLIC ${r3m_fuzz_libs})

add_custom_target(r3m_fuzzers)

# r3m_add_fuzzer(NAME SOURCES...): a libFuzzer program; link what it needs after.
function(r3m_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_compile_options(${name} PRIVATE -Wall -Wextra -fsanitize=fuzzer,address,undefined ${r3m_fuzz_common})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/engine/core/include)
  target_compile_definitions(${name} PRIVATE R3M_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(r3m_fuzzers ${name})
endfunction()

# Mesh readers: no libtorch, no OpenMesh mesh building.
set(r3m_mesh_src ${PROJECT_SOURCE_DIR}/engine/mesh/src)
r3m_add_fuzzer(r3m_fuzz_mesh fuzz_mesh.cpp ${r3m_mesh_src}/read_context.cpp ${r3m_mesh_src}/text_scan.cpp
               ${r3m_mesh_src}/read_obj.cpp ${r3m_mesh_src}/read_ply.cpp ${r3m_mesh_src}/read_off.cpp
               ${r3m_mesh_src}/read_stl.cpp ${r3m_mesh_src}/corner_merge.cpp)
target_include_directories(r3m_fuzz_mesh PRIVATE ${PROJECT_SOURCE_DIR}/engine/mesh/include)
target_link_libraries(r3m_fuzz_mesh PRIVATE OpenMeshCore)

# The zip checker that runs before libtorch sees any archive.
r3m_add_fuzzer(r3m_fuzz_zip fuzz_zip.cpp ${PROJECT_SOURCE_DIR}/engine/core/src/zip_check.cpp)
target_link_libraries(r3m_fuzz_zip PRIVATE ZLIB::ZLIB)

# The BPE tokenizer with CLIP's real vocabulary.
set(r3m_clip_src ${PROJECT_SOURCE_DIR}/engine/clip/src)
r3m_add_fuzzer(r3m_fuzz_tokenizer fuzz_tokenizer.cpp ${r3m_clip_src}/tokenizer.cpp ${r3m_clip_src}/unicode_text.cpp)
target_include_directories(r3m_fuzz_tokenizer PRIVATE ${PROJECT_SOURCE_DIR}/engine/clip/include ${r3m_clip_src})
target_link_libraries(r3m_fuzz_tokenizer PRIVATE PkgConfig::PCRE2 ZLIB::ZLIB)
target_compile_definitions(r3m_fuzz_tokenizer PRIVATE R3M_SHARED_DATA="${PROJECT_SOURCE_DIR}/tests/data/shared")

# Harnesses over libtorch-backed readers.
foreach(target pickle weights safetensors checkpoint config)
  r3m_add_fuzzer(r3m_fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(r3m_fuzz_${target} PRIVATE ${r3m_clip_src})
  target_link_libraries(r3m_fuzz_${target} PRIVATE r3m_fuzz_engine)
endforeach()

# Writes the seed corpora of tests/data/fuzz_seeds (run by hand when a format
# changes: build-fuzz/tests/fuzz/r3m_fuzz_make_seeds tests/data/fuzz_seeds).
add_executable(r3m_fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp ${PROJECT_SOURCE_DIR}/tests/clip/format_writers.cpp)
target_compile_options(r3m_fuzz_make_seeds PRIVATE -Wall -Wextra ${r3m_fuzz_instrument})
target_link_options(r3m_fuzz_make_seeds PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
target_include_directories(r3m_fuzz_make_seeds PRIVATE ${r3m_clip_src})
target_link_libraries(r3m_fuzz_make_seeds PRIVATE r3m_fuzz_engine)
