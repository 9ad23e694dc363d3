# tests/fuzz — the config loader, the diameter CSV and the checkpoint reader under libFuzzer with
# AddressSanitizer and UBSan. A standalone project (clang only), configured by
# tests/fuzz/run_fuzz.sh:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ && cmake --build build-fuzz
cmake_minimum_required(VERSION 3.20)
project(tabletsim_fuzz LANGUAGES C CXX)  # (C: FindHDF5 probes with a C file)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: -DCMAKE_CXX_COMPILER=clang++ (apt-get install clang libclang-rt-14-dev)")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
set(SRC ${CMAKE_CURRENT_SOURCE_DIR}/../../src)
set(CONFIG_SOURCES ${SRC}/io/config.cpp ${SRC}/scenario/run_config.cpp
  ${SRC}/scenario/config_keys.cpp ${SRC}/scenario/build.cpp ${SRC}/engine/resolve_model.cpp
  ${SRC}/model/contact_law.cpp)
set(SANITIZERS address,undefined)
set(FUZZ_COMPILE_FLAGS -g -O1 -fno-sanitize-recover=undefined)
# The config loader's sources, compiled once for the two fuzzers that read configs (instrumented
# for libFuzzer, whose main only the fuzzers link).
add_library(fuzz_config_sources OBJECT ${CONFIG_SOURCES})
target_include_directories(fuzz_config_sources PRIVATE ${SRC})
target_compile_options(fuzz_config_sources PRIVATE ${FUZZ_COMPILE_FLAGS}
  -fsanitize=fuzzer-no-link,${SANITIZERS})
target_link_libraries(fuzz_config_sources PRIVATE Eigen3::Eigen tomlplusplus::tomlplusplus)
foreach(target config diameters)
  add_executable(fuzz_${target} fuzz_${target}.cpp $<TARGET_OBJECTS:fuzz_config_sources>)
  target_link_libraries(fuzz_${target} PRIVATE Eigen3::Eigen tomlplusplus::tomlplusplus)
endforeach()
add_executable(fuzz_checkpoint fuzz_checkpoint.cpp ${SRC}/io/checkpoint.cpp ${SRC}/io/state_file.cpp
  ${SRC}/io/h5_memory_file.cpp ${SRC}/io/output_file.cpp ${SRC}/io/run_directory.cpp)
target_link_libraries(fuzz_checkpoint PRIVATE Eigen3::Eigen hdf5::hdf5 ZLIB::ZLIB
  nlohmann_json::nlohmann_json)
foreach(target config diameters checkpoint)
  target_include_directories(fuzz_${target} PRIVATE ${SRC})
  target_compile_options(fuzz_${target} PRIVATE ${FUZZ_COMPILE_FLAGS} -fsanitize=fuzzer,${SANITIZERS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,${SANITIZERS})
endforeach()
