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

# Debian's ccache (scripts/setup.sh installs it) as the compiler launcher when it is there:
# developers and CI build on the same machine, and `make test` compiles two trees from scratch
# in every fresh clone. The cache is one folder outside the clone, shared by every clone and
# both trees: $CCACHE_DIR, else ${XDG_CACHE_HOME:-$HOME/.cache}/unisat-ccache. Paths under
# the clone are hashed relative to it (base_dir) and the working directory is not hashed
# (hash_dir false), so another clone in another folder hits the same entries. The
# precompiled headers are cached too: CMake passes them with -include, and ccache needs the
# sloppiness pch_defines and time_macros for them (include_file_mtime and _ctime: a fresh
# clone's files are all newer than the compile start's second, which would turn direct mode
# off). UNISAT_CCACHE=OFF, or a CMAKE_CXX_COMPILER_LAUNCHER of one's own, builds without it.
option(UNISAT_CCACHE "Use ccache (when installed) as the compiler launcher, cache outside the clone" ON)
if(UNISAT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(UNISAT_CCACHE_PROGRAM ccache)
  if(UNISAT_CCACHE_PROGRAM)
    if(DEFINED ENV{CCACHE_DIR})
      set(_unisat_ccache_dir "$ENV{CCACHE_DIR}")
    elseif(DEFINED ENV{XDG_CACHE_HOME})
      set(_unisat_ccache_dir "$ENV{XDG_CACHE_HOME}/unisat-ccache")
    else()
      set(_unisat_ccache_dir "$ENV{HOME}/.cache/unisat-ccache")
    endif()
    set(CMAKE_CXX_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env "CCACHE_DIR=${_unisat_ccache_dir}" "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}"
        CCACHE_NOHASHDIR=1 "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
        ${UNISAT_CCACHE_PROGRAM})
    message(STATUS "ccache: ${UNISAT_CCACHE_PROGRAM}, cache in ${_unisat_ccache_dir} (ccache -s -d DIR for its hits)")
  endif()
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
