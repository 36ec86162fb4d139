add_executable(vild main.cc cli_util.cc commands_env.cc commands_bench.cc commands_bench_vild.cc commands_rl.cc commands_data.cc commands_generate.cc commands_train.cc commands_score.cc commands_sweep.cc commands_table.cc commands_report.cc commands_bench_policy.cc)
target_link_libraries(vild PRIVATE vild_learn vild_methods vild_exp CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(vild PRIVATE VILD_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
                                        VILD_EXPERTS_DIR="${PROJECT_SOURCE_DIR}/experts"
                                        VILD_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
target_precompile_headers(vild REUSE_FROM vild_learn)
if(VILD_MPI)
  target_sources(vild PRIVATE commands_bench_mpi.cc)
  target_link_libraries(vild PRIVATE vild_exp_mpi vild_learn_mpi)
  target_compile_definitions(vild PRIVATE VILD_WITH_MPI=1)
endif()

# The commit the binary was built from (`vild --version`, `vild report`), refreshed at every build.
add_custom_target(vild_git_commit
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/vild_git_commit.h -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/vild_git_commit.h)
add_dependencies(vild vild_git_commit)
target_include_directories(vild PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
vild_set_warnings(vild)

# LibTorch allocates and frees thousands of small tensors per update; tcmalloc serves them 4-11 % faster than
# glibc's malloc here (docs/benchmarks.md, "the allocator"); the numbers are the same either way.
if(VILD_TCMALLOC)
  find_library(VILD_TCMALLOC_LIBRARY NAMES tcmalloc_minimal tcmalloc)
  if(VILD_TCMALLOC_LIBRARY)
    target_link_libraries(vild PRIVATE ${VILD_TCMALLOC_LIBRARY})
  else()
    message(WARNING "VILD_TCMALLOC: libtcmalloc_minimal not found (scripts/setup.sh installs it); using glibc malloc")
  endif()
endif()
