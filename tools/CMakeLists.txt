add_executable(vild main.cc cli_util.cc commands_env.cc commands_bench.cc commands_bench_vild.cc commands_rl.cc commands_data.cc commands_generate.cc commands_train.cc commands_score.cc)
target_link_libraries(vild PRIVATE vild_learn CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(vild PRIVATE VILD_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
                                        VILD_EXPERTS_DIR="${PROJECT_SOURCE_DIR}/experts")
target_precompile_headers(vild REUSE_FROM vild_learn)
vild_set_warnings(vild)
