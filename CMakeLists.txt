# tabletsim — DEM simulator of pharmaceutical tablet compaction (top-level build)
cmake_minimum_required(VERSION 3.20)
project(tabletsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are not supported: use cmake -S . -B build")
endif()

option(TABLETSIM_WITH_IO "Build io/, the CLI and output tests (VTK, HDF5, toml++, CLI11)" ON)
option(TABLETSIM_BUILD_TESTS "Build the test suite" ON)
option(TABLETSIM_BUILD_BENCH "Build benchmarks in bench/" ON)
option(TABLETSIM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(TABLETSIM_WITH_MPI "Share series and calibrations among MPI ranks (when MPI is found)" ON)

# No fused multiply-adds anywhere: every add and multiply rounds on its own, so results are the
# same bits whatever the target's instruction set (core/exp.h, engine/kernels/).
add_compile_options(-ffp-contract=off)

set(TABLETSIM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TABLETSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(NLopt 2.7 REQUIRED)  # BOBYQA for calibration (scenario/optimizer.cpp only)
if(TABLETSIM_WITH_IO AND TABLETSIM_WITH_MPI)
  find_package(MPI COMPONENTS C)  # optional: without it, studies run on one machine's cores
endif()

add_subdirectory(src)
if(TABLETSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TABLETSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
