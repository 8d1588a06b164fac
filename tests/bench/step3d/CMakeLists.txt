# Full-step benchmark (3D runtime): scripts/bench-step3d.sh; built, never run by CTest.
add_executable(sds_bench_step3d bench_step3d.cpp)
set_target_properties(sds_bench_step3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(sds_bench_step3d PRIVATE sds_app)
target_compile_definitions(sds_bench_step3d PRIVATE SDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Per-pass timings of the 3D step's connectivity and geometry passes: sds_bench_stages3d [CELLS] [REPEATS] [THREADS].
add_executable(sds_bench_stages3d bench_stages3d.cpp)
set_target_properties(sds_bench_stages3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(sds_bench_stages3d PRIVATE sds_sim)
# The 3D embryos' make-up (surface fraction, radii, quality): sds_bench_embryo3d [CELLS...].
add_executable(sds_bench_embryo3d bench_embryo3d.cpp)
set_target_properties(sds_bench_embryo3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(sds_bench_embryo3d PRIVATE sds_topology3d)
add_test(NAME bench/embryo3d-smoke COMMAND sds_bench_embryo3d 200 1000)
set_tests_properties(bench/embryo3d-smoke PROPERTIES LABELS bench-smoke
                     PASS_REGULAR_EXPRESSION "\\{\"bench\":\"embryo3d\",\"results\":\\[\\{\"shape\":\"sphere\",\"asked\":200,")
