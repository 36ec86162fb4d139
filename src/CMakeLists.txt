# --- vild_env: the environment layer (MuJoCo, Box2D, no LibTorch) ---
file(GLOB VILD_MJCF_ASSETS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/assets/mujoco/*.xml)
set(VILD_EMBEDDED_CC ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cc)
string(REPLACE ";" "," VILD_MJCF_ASSET_LIST "${VILD_MJCF_ASSETS}")  # a list survives the command line
add_custom_command(
  OUTPUT ${VILD_EMBEDDED_CC}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${VILD_EMBEDDED_CC} -DFILES=${VILD_MJCF_ASSET_LIST}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${VILD_MJCF_ASSETS} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding MJCF assets"
  VERBATIM)

add_library(vild_env
  env/env.cc
  env/vec_env.cc
  env/thread_pool.cc
  env/registry.cc
  env/wrappers.cc
  envs/classic/pendulum.cc
  envs/box2d/lunar_lander.cc
  envs/mujoco/assets.cc
  envs/mujoco/legacy_inertia.cc
  envs/mujoco/mujoco_env.cc
  envs/mujoco/physics_options.cc
  envs/mujoco/tasks.cc
  ${VILD_EMBEDDED_CC})
target_include_directories(vild_env PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vild_env PUBLIC mujoco::mujoco box2d::box2d Threads::Threads)
vild_set_warnings(vild_env)

# --- vild_data: demonstrations (native HDF5 format, importers, noise models; no LibTorch) and small statistics ---
add_library(vild_data
  core/files.cc
  core/stats.cc
  core/tensorboard.cc
  data/dataset.cc
  data/h5.cc
  data/hdf5_isolation.cc
  data/native_io.cc
  data/import_common.cc
  data/import_vild.cc
  data/import_d4rl.cc
  data/import_robomimic.cc
  data/import_minari.cc
  data/import_csv.cc
  data/noise.cc
  data/generator.cc)
target_include_directories(vild_data PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vild_data PUBLIC vild_env PRIVATE vild_hdf5 nlohmann_json::nlohmann_json)
vild_set_warnings(vild_data)

# --- vild_yaml: YAML files read with errors that name them (configs, sweep grids) ---
add_library(vild_yaml core/yaml_file.cc)
target_include_directories(vild_yaml PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vild_yaml PUBLIC yaml-cpp)
vild_set_warnings(vild_yaml)

# --- vild_exp: experiment grids (sweeps) run as `vild train` child processes; no LibTorch ---
add_library(vild_exp exp/progress.cc exp/report.cc exp/svg_plot.cc exp/sweep.cc exp/sweep_runner.cc exp/table.cc)
target_include_directories(vild_exp PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vild_exp PUBLIC vild_data PRIVATE vild_yaml nlohmann_json::nlohmann_json yaml-cpp)
vild_set_warnings(vild_exp)
# Sweeps across MPI ranks (VILD_MPI): rank 0 hands out the jobs (exp/sweep_mpi.h).
if(VILD_MPI)
  add_library(vild_exp_mpi exp/sweep_mpi.cc)
  target_link_libraries(vild_exp_mpi PUBLIC vild_exp PRIVATE MPI::MPI_CXX)
  vild_set_warnings(vild_exp_mpi)
endif()

# --- vild_learn: networks and RL (LibTorch). Torch's headers are heavy: one precompiled header for all. ---
add_library(vild_learn
  config/rl_config.cc
  core/runtime.cc
  il/discriminator.cc
  il/demo_sampler.cc
  il/posterior.cc
  il/vild.cc
  il/vild_run.cc
  il/method.cc
  il/adversarial.cc
  il/offline.cc
  il/run.cc
  nn/mlp.cc
  nn/policies.cc
  nn/optim.cc
  nn/sharded.cc
  rl/agent.cc
  rl/collective.cc
  rl/gae.cc
  rl/on_policy.cc
  rl/ppo.cc
  rl/trainer.cc
  rl/trpo.cc
  rl/replay_buffer.cc
  rl/sac.cc)
target_include_directories(vild_learn PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(vild_learn SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_link_libraries(vild_learn PUBLIC vild_env vild_data ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS} PRIVATE vild_yaml nlohmann_json::nlohmann_json yaml-cpp)
target_precompile_headers(vild_learn PUBLIC <torch/torch.h>)
vild_set_warnings(vild_learn)
# Data-parallel training on MPI (VILD_MPI): the Collective on MPI_COMM_WORLD (rl/collective_mpi.h).
if(VILD_MPI)
  add_library(vild_learn_mpi rl/collective_mpi.cc)
  target_link_libraries(vild_learn_mpi PUBLIC vild_learn MPI::MPI_CXX)
  target_precompile_headers(vild_learn_mpi REUSE_FROM vild_learn)
  vild_set_warnings(vild_learn_mpi)
endif()

# --- vild_methods: the imitation methods, one file each, registering themselves (il/method.h). An object
# library, so that every method's registration is linked into each program that links it. ---
file(GLOB VILD_METHOD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/il/methods/*.cc)
add_library(vild_methods OBJECT ${VILD_METHOD_SOURCES})
target_link_libraries(vild_methods PUBLIC vild_learn)
target_precompile_headers(vild_methods REUSE_FROM vild_learn)
vild_set_warnings(vild_methods)
