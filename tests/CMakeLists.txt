find_package(GTest REQUIRED)
include(GoogleTest)

# The gym reference models (parity tests only; production code never loads them).
set(VILD_GYM_ASSETS_DIR "${PROJECT_SOURCE_DIR}/../shared/reference/gym_mujoco_assets"
    CACHE PATH "Folder with the original gym 0.10.5 MJCF files, for the parity tests")

# One binary for the env layer (no LibTorch): tests mirror src/.
file(GLOB_RECURSE VILD_ENV_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/envs/mujoco/parity_util.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/env/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/envs/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/data/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/exp/*_test.cc)
add_executable(vild_env_tests ${VILD_ENV_TEST_SOURCES})
# vild_hdf5: the data tests write their own (also deliberately broken) files with the HDF5 C API.
target_link_libraries(vild_env_tests PRIVATE vild_env vild_data vild_exp vild_hdf5 GTest::gmock GTest::gtest GTest::gtest_main)
target_compile_definitions(vild_env_tests PRIVATE VILD_GYM_ASSETS_DIR="${VILD_GYM_ASSETS_DIR}"
                           VILD_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vild_set_warnings(vild_env_tests)
gtest_discover_tests(vild_env_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS env)

# One binary for the learning library (LibTorch), sharing the library's precompiled header.
file(GLOB_RECURSE VILD_LEARN_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/nn/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/rl/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/il/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/config/*_test.cc)
add_executable(vild_learn_tests ${VILD_LEARN_TEST_SOURCES} testing/torch_threads.cc)
target_link_libraries(vild_learn_tests PRIVATE vild_learn vild_methods GTest::gtest GTest::gtest_main)
target_precompile_headers(vild_learn_tests REUSE_FROM vild_learn)
target_compile_definitions(vild_learn_tests PRIVATE VILD_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
                           VILD_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vild_set_warnings(vild_learn_tests)
gtest_discover_tests(vild_learn_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS learn)

# The CLI: a shell test per command that the library tests do not reach.
add_test(NAME cli.ScoreIsMeanOfLast100AndStandardErrorOverRuns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/score_test.sh $<TARGET_FILE:vild>)
set_tests_properties(cli.ScoreIsMeanOfLast100AndStandardErrorOverRuns PROPERTIES LABELS cli)
add_test(NAME cli.TrainInitPolicyStepZeroReturnAboveMinus400
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/train_init_policy_test.sh $<TARGET_FILE:vild> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.TrainInitPolicyStepZeroReturnAboveMinus400 PROPERTIES LABELS cli)
# Bad input, full disks, kills and concurrent use (issue 32): one test per case of the script.
foreach(case OutOfRangeFlagsAreUsageErrorsWithStatus2 SetValuesAreRangeCheckedInTheirOwnType
             MessagesNameTheFileAndHaveThePrefix ResumeTakesOnlyStepsAndNeverShortensARun ResumeNeverLosesRowsOnDisk
             AFullDiskIsACleanErrorAndKeepsThePreviousFiles OneProcessPerRunDirectory)
  add_test(NAME cli.Reliability.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/reliability_test.sh $<TARGET_FILE:vild> ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(cli.Reliability.${case} PROPERTIES LABELS cli)
endforeach()
if(VILD_TCMALLOC AND VILD_TCMALLOC_LIBRARY)
  set(VILD_EXPECTED_MALLOC tcmalloc)
else()
  set(VILD_EXPECTED_MALLOC glibc)
endif()
add_test(NAME cli.VersionNamesCommitLibTorch1p13BlasAndMalloc
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/version_test.sh $<TARGET_FILE:vild> ${VILD_EXPECTED_MALLOC})
set_tests_properties(cli.VersionNamesCommitLibTorch1p13BlasAndMalloc PROPERTIES LABELS cli)

# `vild sweep` (issue 33): run, re-run, kill -9 and restart, a failing job, a bad grid.
add_test(NAME cli.SweepRunsEachJobOnceAndResumesAfterKill9
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_test.sh $<TARGET_FILE:vild>)
set_tests_properties(cli.SweepRunsEachJobOnceAndResumesAfterKill9 PROPERTIES LABELS cli TIMEOUT 600)

# `vild report` (issue 33): the page and the SVG figures from fixture runs (tests/data/report_runs: two VILD-SAC
# and two GAIL-SAC Pendulum runs of 3,000 steps), then the page opened in headless chromium.
add_test(NAME cli.ReportWritesOnePageAndThreeSvgFigures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_test.sh $<TARGET_FILE:vild> ${CMAKE_BINARY_DIR}/test-artifacts)
set_tests_properties(cli.ReportWritesOnePageAndThreeSvgFigures PROPERTIES LABELS cli TIMEOUT 300)

# TensorBoard event files of a real run (issue 33), read by an independent reader (Debian's python3-crc32c).
add_test(NAME cli.TensorBoardEventsMatchEveryProgressRowAndResumeStartsASession
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/tensorboard_test.py $<TARGET_FILE:vild>)
set_tests_properties(cli.TensorBoardEventsMatchEveryProgressRowAndResumeStartsASession PROPERTIES LABELS cli TIMEOUT 300)

# `mpirun -np 2 vild sweep` (issue 34), in builds with VILD_MPI; the data-parallel updates under mpirun -np 2.
if(VILD_MPI)
  add_executable(vild_mpi_tests mpi/trpo_data_parallel_test.cc)
  target_link_libraries(vild_mpi_tests PRIVATE vild_learn_mpi GTest::gtest)
  target_precompile_headers(vild_mpi_tests REUSE_FROM vild_learn)
  vild_set_warnings(vild_mpi_tests)
  add_test(NAME mpi.DataParallelTrpoOnTwoRanksEqualsOneProcess
           COMMAND mpirun -np 2 --allow-run-as-root --oversubscribe --bind-to none $<TARGET_FILE:vild_mpi_tests>)
  set_tests_properties(mpi.DataParallelTrpoOnTwoRanksEqualsOneProcess PROPERTIES LABELS mpi TIMEOUT 300
                       ENVIRONMENT "OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
  add_executable(vild_mpi_trainer_tests mpi/vild_data_parallel_test.cc)
  target_link_libraries(vild_mpi_trainer_tests PRIVATE vild_learn_mpi vild_methods GTest::gtest)
  target_precompile_headers(vild_mpi_trainer_tests REUSE_FROM vild_learn)
  vild_set_warnings(vild_mpi_trainer_tests)
  add_test(NAME mpi.DataParallelVildTrpoOnTwoRanksLearnsAndRanks
           COMMAND mpirun -np 2 --allow-run-as-root --oversubscribe --bind-to none $<TARGET_FILE:vild_mpi_trainer_tests>)
  set_tests_properties(mpi.DataParallelVildTrpoOnTwoRanksLearnsAndRanks PROPERTIES LABELS mpi TIMEOUT 300
                       ENVIRONMENT "OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
  add_test(NAME cli.MpiTrainResumesBitIdenticallyOnTwoRanksAndRefusesOtherRankCounts
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/train_mpi_test.sh $<TARGET_FILE:vild> ${PROJECT_SOURCE_DIR}/datasets)
  set_tests_properties(cli.MpiTrainResumesBitIdenticallyOnTwoRanksAndRefusesOtherRankCounts PROPERTIES LABELS cli
                       TIMEOUT 600)
  add_test(NAME cli.MpiSweepRunsEachJobOnceOnTwoRanksAndResumesAfterAKill
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_mpi_test.sh $<TARGET_FILE:vild>)
  set_tests_properties(cli.MpiSweepRunsEachJobOnceOnTwoRanksAndResumesAfterAKill PROPERTIES LABELS cli TIMEOUT 600)
endif()

# The fuzz targets replayed on their seed corpus (and the native loader on files that crash or hang libhdf5 in
# process): no crash, no hang, no sanitizer report under scripts/sanitize.sh.
add_test(NAME fuzz.ReplayNativeLoaderCorpusAndDamagedFiles
         COMMAND fuzz_replay_native_loader ${PROJECT_SOURCE_DIR}/fuzz/corpus/native_loader
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/damaged)
add_test(NAME fuzz.ReplayImportersCorpus COMMAND fuzz_replay_importers ${PROJECT_SOURCE_DIR}/fuzz/corpus/importers)
add_test(NAME fuzz.ReplayConfigCorpus COMMAND fuzz_replay_config ${PROJECT_SOURCE_DIR}/fuzz/corpus/config)
set_tests_properties(fuzz.ReplayNativeLoaderCorpusAndDamagedFiles fuzz.ReplayImportersCorpus fuzz.ReplayConfigCorpus
                     PROPERTIES LABELS fuzz ENVIRONMENT "VILD_HDF5_TIMEOUT=5" TIMEOUT 120)
