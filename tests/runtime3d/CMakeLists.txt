# Tests of the 3D topology (runtime/topology3d): the complex's 3D invariants, embryos, flips,
# division, movement, death, quality, and the random-operation property test. Label runtime3d.
file(GLOB SDS_RUNTIME3D_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(sds_runtime3d_tests ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${SDS_RUNTIME3D_TEST_SOURCES})
target_link_libraries(sds_runtime3d_tests PRIVATE sds_topology3d Catch2::Catch2)
target_compile_definitions(sds_runtime3d_tests PRIVATE SDS_RUNTIME3D_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                                                     SDS_RUNTIME3D_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
catch_discover_tests(sds_runtime3d_tests PROPERTIES LABELS runtime3d)

# Division throughput benchmark (not a test): prints a table and a JSON line.
add_executable(sds_bench_divide3d ${CMAKE_CURRENT_SOURCE_DIR}/bench_divide3d.cpp)
target_link_libraries(sds_bench_divide3d PRIVATE sds_topology3d)
