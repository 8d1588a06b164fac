# Benchmarks are run by scripts/bench-check.sh, never by CTest. CTest only runs a
# smoke test: a small generated genome (500 lines) must check with no
# diagnostic at all. Nothing here is timed.
add_test(NAME bench/check-smoke
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/smoke_check.py ${SDSC}
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke.genome 500)
set_tests_properties(bench/check-smoke PROPERTIES LABELS bench-smoke)

# Kernel benchmark: interpreter vs JIT -O0/-O2 vs hand-written C++ (-O3).
# Run with scripts/bench-kernels.sh; built with the tests, never run by CTest.
add_executable(sds_bench_kernels kernels/bench_kernels.cpp kernels/handwritten.cpp)
target_link_libraries(sds_bench_kernels PRIVATE sds_driver)
target_compile_definitions(sds_bench_kernels PRIVATE SDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_source_files_properties(kernels/handwritten.cpp PROPERTIES COMPILE_OPTIONS "-O3;-march=native")

# Full-step benchmark (2D runtime): scripts/bench-step.sh; built, never run by CTest.
add_executable(sds_bench_step step/bench_step.cpp)
target_link_libraries(sds_bench_step PRIVATE sds_app)
target_compile_definitions(sds_bench_step PRIVATE SDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(step3d)  # full 3D step benchmark (scripts/bench-step3d.sh)
