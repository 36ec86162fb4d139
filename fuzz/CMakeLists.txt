# libFuzzer targets (issue 32). Without VILD_FUZZ (any compiler): replay executables that run each target once on
# every file of its seed corpus and on the damaged files in tests/data/damaged/, as CTest cases (tests/CMakeLists.txt).
if(NOT VILD_FUZZ)
  foreach(target native_loader importers config)
    add_executable(fuzz_replay_${target} ${target}_fuzz.cc replay_main.cc)
    vild_set_warnings(fuzz_replay_${target})
  endforeach()
  target_link_libraries(fuzz_replay_native_loader PRIVATE vild_data)
  target_link_libraries(fuzz_replay_importers PRIVATE vild_data)
  target_link_libraries(fuzz_replay_config PRIVATE vild_learn vild_methods)
  target_compile_definitions(fuzz_replay_config PRIVATE VILD_FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
  return()
endif()

# With VILD_FUZZ: clang only, configured by scripts/fuzz.sh, which also compiles the libraries with
# -fsanitize=fuzzer-no-link,address,undefined so the fuzzers see their coverage.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VILD_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++): scripts/fuzz.sh sets it up")
endif()
foreach(target native_loader importers config)
  add_executable(fuzz_${target} ${target}_fuzz.cc)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(fuzz_native_loader PRIVATE vild_data)
target_link_libraries(fuzz_importers PRIVATE vild_data)
target_link_libraries(fuzz_config PRIVATE vild_learn vild_methods)
target_compile_definitions(fuzz_config PRIVATE VILD_FUZZ_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
