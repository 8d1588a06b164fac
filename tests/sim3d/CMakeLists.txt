# The 3D step (issue 5, runtime/sim/step3d.cpp, adjacency3d): label sim3d.
add_executable(sds_sim3d_tests main.cpp step3d_test.cpp adjacency3d_reuse_test.cpp operator3d_test.cpp collision3d_threads_test.cpp
               quality3d_threads_test.cpp)
target_link_libraries(sds_sim3d_tests PRIVATE sds_sim Catch2::Catch2)
catch_discover_tests(sds_sim3d_tests PROPERTIES LABELS sim3d)
