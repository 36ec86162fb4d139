add_executable(vild main.cc commands_env.cc commands_bench.cc)
target_link_libraries(vild PRIVATE vild_env CLI11::CLI11 nlohmann_json::nlohmann_json)
vild_set_warnings(vild)
