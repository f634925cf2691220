# Fuzz targets (docs/reliability.md, "Fuzzing"). Each target's source defines
# LLVMFuzzerTestOneInput; its committed corpus is tests/fuzz/<name>/.
#   SLAMBOT_FUZZ=ON (clang, tools/fuzz/run): libFuzzer binaries fuzz_<name>, everything
#     instrumented for coverage and built with ASan+UBSan (the top-level CMakeLists).
#   otherwise: fuzz_<name>_corpus, the target with corpus_main.cpp, and a ctest entry that
#     replays the committed corpus, so that every input ever found or written stays a test.
set(SLAMBOT_FUZZ_TARGETS scenario replay npz)
foreach(name ${SLAMBOT_FUZZ_TARGETS})
  if(SLAMBOT_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} fuzz_${name}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${name}_corpus)
    add_executable(${exe} fuzz_${name}.cpp corpus_main.cpp)
    add_test(NAME fuzz_corpus_${name}
      COMMAND ${exe} ${CMAKE_SOURCE_DIR}/tests/fuzz/${name}
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  endif()
  target_link_libraries(${exe} PRIVATE sim)
  target_compile_definitions(${exe} PRIVATE SLAMBOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
