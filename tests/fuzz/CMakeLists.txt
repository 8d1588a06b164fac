# Front-end fuzzing. The entry (fuzz_frontend.cpp) is built twice:
#  - always, as sds_fuzz_replay: a CTest that replays the seed corpus (every
#    genome in tests/, examples/, stdlib/, plus seeds/) and every saved
#    reproducer in regressions/ through the ordinary build;
#  - with SDS_FUZZ (clang-19), as the libFuzzer target fuzz_frontend, with the
#    compiler libraries instrumented for coverage, ASan and UBSan.
# scripts/fuzz.sh configures build-fuzz and runs it.

set(SDS_FUZZ_DEFS
  SDS_FUZZ_ROOT="${CMAKE_CURRENT_SOURCE_DIR}/root"
  SDS_FUZZ_STDLIB="${PROJECT_SOURCE_DIR}/stdlib")

add_executable(sds_fuzz_replay replay_main.cpp fuzz_frontend.cpp)
target_link_libraries(sds_fuzz_replay PRIVATE sds_driver)
target_compile_definitions(sds_fuzz_replay PRIVATE ${SDS_FUZZ_DEFS})
add_test(NAME fuzz/replay
  COMMAND sds_fuzz_replay
    --genomes ${PROJECT_SOURCE_DIR}/tests --genomes ${PROJECT_SOURCE_DIR}/examples
    --genomes ${PROJECT_SOURCE_DIR}/stdlib
    ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set_tests_properties(fuzz/replay PROPERTIES LABELS "fuzz;e2e" TIMEOUT 600)

if(SDS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SDS_FUZZ needs clang (configure with CC=clang-19 CXX=clang++-19)")
  endif()
  # Everything the input reaches is instrumented: coverage for libFuzzer, and
  # ASan + UBSan (UBSan aborts, so libFuzzer sees each report as a crash).
  set(SDS_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  foreach(lib sds_support sds_ast sds_model sds_parse sds_sema sds_driver)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${SDS_FUZZ_SAN})
  endforeach()
  # Whatever links the instrumented libraries needs the sanitizer runtimes.
  target_link_options(sds_support INTERFACE -fsanitize=address,undefined)

  add_executable(fuzz_frontend fuzz_frontend.cpp)
  target_link_libraries(fuzz_frontend PRIVATE sds_driver)
  target_compile_definitions(fuzz_frontend PRIVATE ${SDS_FUZZ_DEFS} SDS_LIBFUZZER=1)
  target_compile_options(fuzz_frontend PRIVATE -fsanitize=fuzzer ${SDS_FUZZ_SAN})
  target_link_options(fuzz_frontend PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_options(sds_fuzz_replay PRIVATE ${SDS_FUZZ_SAN})
endif()
