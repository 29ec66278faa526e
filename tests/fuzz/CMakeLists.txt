# Fuzz targets (tests/fuzz/fuzz_NAME.cpp, each an LLVMFuzzerTestOneInput) and their corpus
# (tests/fuzz/corpus/NAME/).
#
#  - Every tree but a fuzzing one builds fuzz_replay_NAME (the target + replay_main.cpp, no
#    libFuzzer) and runs it over the committed corpus as the ctest "fuzz replay: NAME", so
#    `make test` replays the corpus in the Release and the ASan+UBSan trees.
#  - A clang tree configured with -DUNISAT_FUZZ=ON (`make fuzz`, build-fuzz/) builds the
#    libFuzzer executables fuzz_NAME (-fsanitize=fuzzer,address,undefined; the libraries get
#    -fsanitize=fuzzer-no-link,address,undefined from unisat_warnings, top-level CMakeLists.txt)
#    and registers the same ctests with the fuzzer itself running the corpus once (-runs=0).
set(UNISAT_FUZZ_TARGETS mission_request scan bundle ws_command http_path http_front)
set(_corpus_root "${CMAKE_CURRENT_SOURCE_DIR}/corpus")

foreach(_name IN LISTS UNISAT_FUZZ_TARGETS)
  set(_corpus "${_corpus_root}/${_name}")
  if(UNISAT_FUZZ)
    set(_exe fuzz_${_name})
    add_executable(${_exe} fuzz_${_name}.cpp)
    target_link_options(${_exe} PRIVATE -fsanitize=fuzzer)
    set(_command $<TARGET_FILE:${_exe}> -runs=0 "${_corpus}")
  else()
    set(_exe fuzz_replay_${_name})
    add_executable(${_exe} fuzz_${_name}.cpp replay_main.cpp)
    set(_command $<TARGET_FILE:${_exe}> "${_corpus}")
    if(UNISAT_SANITIZE)
      # As the Catch tests (tests/CMakeLists.txt): the harness is not the hot code, the
      # libraries it calls stay -O2.
      target_compile_options(${_exe} PRIVATE -O0)
    endif()
  endif()
  target_link_libraries(${_exe} PRIVATE unisat_api unisat_warnings)
  add_test(NAME "fuzz replay: ${_name}" COMMAND ${_command})
  set_tests_properties("fuzz replay: ${_name}" PROPERTIES TIMEOUT 300)
endforeach()
# The HTTP path runs the real service: the mission manager, its sessions and the SQLite store;
# the front runs the real network front (server/http/http_server.h) and server/http/front.h.
foreach(_name http_path http_front)
  if(UNISAT_FUZZ)
    target_link_libraries(fuzz_${_name} PRIVATE unisat_cli)
  else()
    target_link_libraries(fuzz_replay_${_name} PRIVATE unisat_cli)
  endif()
endforeach()
