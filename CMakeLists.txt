cmake_minimum_required(VERSION 3.25)
project(reckon VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(RECKON_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(RECKON_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RECKON_BUILD_TESTS "Build the test suite" ON)
# Unity builds compile each target's sources in batches of eight, so that the heavy headers
# (Eigen, nlohmann-json, GoogleTest, Beast) are parsed and their inline code generated once per
# batch instead of once per file: a cold gcc build in about 37 % less CPU time (1675 -> 1050 s
# here, docs/testing.md). deploy/build.sh and deploy/test.sh turn it on; off, every file is its
# own translation unit (quicker to rebuild one file while editing). Every source must therefore
# also compile next to its batch neighbours: no two files of a target may define the same name in
# an anonymous namespace.
option(RECKON_UNITY_BUILD "Compile each target's sources in batches (CMAKE_UNITY_BUILD)" OFF)
if(RECKON_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
option(RECKON_FUZZ_INSTRUMENT "clang only: instrument every library for libFuzzer's coverage (the fuzz build directory)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod>=1.6)

# Beast speaks std::string_view like the rest of the code.
add_compile_definitions(BOOST_BEAST_USE_STD_STRING_VIEW)

# Warnings are set per target (see reckon_set_warnings) so third-party headers keep their own.
function(reckon_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(RECKON_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(RECKON_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(RECKON_FUZZ_INSTRUMENT)
    # ASan and UBSan everywhere, so that what the fuzzers and the suites run into is seen. The
    # fuzzers' coverage is added only where hostile input is parsed (reckon_fuzz_coverage below).
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# libFuzzer's coverage (-fsanitize=fuzzer-no-link) costs about 30 % of a file's compile time under
# clang (the gateway's heaviest batch: 142 -> 98 s). It guides the fuzzers only through the code
# that reads what they feed it, so it goes on the libraries that parse requests, frames, key and
# configuration files (reckon_fuzz_coverage TARGET) and on the parsers inside reckon_common
# (reckon_fuzz_coverage SOURCES ...), not on the estimators, the simulator or the tests.
function(reckon_fuzz_coverage kind)
  if(NOT RECKON_FUZZ_INSTRUMENT)
    return()
  endif()
  if(kind STREQUAL "TARGET")
    target_compile_options(${ARGV1} PRIVATE -fsanitize=fuzzer-no-link)
  elseif(kind STREQUAL "SOURCES")
    # A source with its own options leaves its unity batch and compiles alone.
    set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  else()
    message(FATAL_ERROR "reckon_fuzz_coverage: TARGET name or SOURCES files..., not ${kind}")
  endif()
endfunction()

add_subdirectory(common)
add_subdirectory(node)
add_subdirectory(gateway)

if(RECKON_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
