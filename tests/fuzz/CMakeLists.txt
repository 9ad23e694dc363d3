# tests/fuzz — the config loader under libFuzzer with AddressSanitizer and UBSan. A standalone
# project (clang only), configured by tests/fuzz/run_fuzz.sh:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ && cmake --build build-fuzz
cmake_minimum_required(VERSION 3.20)
project(tabletsim_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: -DCMAKE_CXX_COMPILER=clang++ (apt-get install clang libclang-rt-14-dev)")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
set(SRC ${CMAKE_CURRENT_SOURCE_DIR}/../../src)
add_executable(fuzz_config fuzz_config.cpp ${SRC}/io/config.cpp ${SRC}/scenario/run_config.cpp
  ${SRC}/scenario/config_keys.cpp ${SRC}/model/contact_law.cpp)
target_include_directories(fuzz_config PRIVATE ${SRC})
target_link_libraries(fuzz_config PRIVATE Eigen3::Eigen tomlplusplus::tomlplusplus)
target_compile_options(fuzz_config PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(fuzz_config PRIVATE -fsanitize=fuzzer,address,undefined)
