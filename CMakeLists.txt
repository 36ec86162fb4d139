cmake_minimum_required(VERSION 3.22)
project(vild VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(VILD_STANDALONE ON)
else()
  set(VILD_STANDALONE OFF)
endif()

option(VILD_BUILD_TESTS "Build the GoogleTest suite" ${VILD_STANDALONE})
option(VILD_BUILD_CLI "Build the vild command-line tool" ${VILD_STANDALONE})
option(VILD_WARNINGS_AS_ERRORS "Treat warnings in vild's own targets as errors" OFF)
option(VILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang; scripts/fuzz.sh)" OFF)
option(VILD_PYTHON "Build the vild Python module (pybind11; python/)" ON)
option(VILD_MPI "Sweeps across the ranks of an mpirun (OpenMPI; off: the build and behaviour without MPI)" ON)
option(VILD_TCMALLOC "Link the vild CLI against tcmalloc when found (faster LibTorch updates: docs/benchmarks.md)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The Python module links the static libraries into a shared object: they need position-independent code. -fPIC
# for every target (not CMake's POSITION_INDEPENDENT_CODE, which gives executables -fPIE), so that the programs
# can keep reusing vild_learn's precompiled header.
if(VILD_PYTHON)
  add_compile_options(-fPIC)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(VildWarnings)

# Dependencies: Debian 12 packages only (scripts/setup.sh installs them). Imported targets carry their
# include directories as SYSTEM, so their headers never raise our warnings.
find_package(Threads REQUIRED)
find_package(mujoco 2.2.2 REQUIRED)
find_package(box2d 2.4.1 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Torch REQUIRED)
find_package(yaml-cpp REQUIRED)
enable_language(C)  # FindHDF5 probes the C library with a C test program
find_package(HDF5 REQUIRED COMPONENTS C)
if(VILD_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(WARNING "VILD_MPI: no MPI found (scripts/setup.sh installs OpenMPI); building without MPI")
    set(VILD_MPI OFF)
  endif()
endif()

# HDF5 (demonstration files): the imported target when FindHDF5 provides one, else its variables.
if(TARGET hdf5::hdf5)
  add_library(vild_hdf5 INTERFACE)
  target_link_libraries(vild_hdf5 INTERFACE hdf5::hdf5)
else()
  add_library(vild_hdf5 INTERFACE)
  target_include_directories(vild_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(vild_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
  target_compile_definitions(vild_hdf5 INTERFACE ${HDF5_DEFINITIONS})
endif()

add_subdirectory(src)
if(VILD_FUZZ OR VILD_BUILD_TESTS)
  add_subdirectory(fuzz)  # the fuzzers, or (tests) their corpus replays
endif()
if(VILD_BUILD_CLI)
  add_subdirectory(tools)
endif()
if(VILD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VILD_PYTHON AND VILD_BUILD_CLI)
  add_subdirectory(python)  # the `vild` Python module, and its pytest suite with the tests
endif()
