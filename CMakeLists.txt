cmake_minimum_required(VERSION 3.25)
project(unisat VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(UNISAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UNISAT_WEB "Build the browser app from web/ (node and web/node_modules) and run its browser tests" ON)
option(UNISAT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; `make fuzz`)" OFF)
# Precompiled headers for the libraries and the tests: nlohmann/json, Eigen, Beast and Catch2 are
# parsed once per target instead of once per file (most of `make test`'s time is compiling two
# trees). OFF checks that every file still includes what it uses.
option(UNISAT_PCH "Precompile the third-party headers each target uses most" ON)

# LLVM's linker when it is there (scripts/setup.sh installs Debian's lld): it links a test
# executable in 0.6 s where GNU ld takes 1.5 s (measured on the sanitizer tree's test_server),
# and `make test` links about a hundred executables.
include(CheckLinkerFlag)
check_linker_flag(CXX "-fuse-ld=lld" UNISAT_HAVE_LLD)
if(UNISAT_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# Warning flags are private to our own targets.
add_library(unisat_warnings INTERFACE)
target_compile_options(unisat_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(UNISAT_SANITIZE)
  target_compile_options(unisat_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(unisat_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(UNISAT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "UNISAT_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  if(UNISAT_SANITIZE)
    message(FATAL_ERROR "UNISAT_FUZZ brings its own sanitizers: do not combine it with UNISAT_SANITIZE")
  endif()
  # Every target of ours gets libFuzzer's coverage instrumentation and ASan+UBSan; the fuzz
  # executables add -fsanitize=fuzzer (libFuzzer's main) at link time (tests/fuzz).
  target_compile_options(unisat_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                   -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(unisat_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(engine)
add_subdirectory(api)
add_subdirectory(db)
add_subdirectory(server)
if(UNISAT_WEB)
  add_subdirectory(web ${PROJECT_BINARY_DIR}/web-cmake)  # build/web itself is the built app
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
