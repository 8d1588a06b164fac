# --- 3D collisions, Physics<3>, boundary surfaces and their outputs (label surface) ---
add_executable(sds_surface_tests main.cpp collision3d_test.cpp physics3d_test.cpp surface_test.cpp io3d_test.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/../collision/alloc_count.cpp)
target_link_libraries(sds_surface_tests PRIVATE sds_collision sds_surface sds_surface_io sds_physics sds_io
                      Catch2::Catch2)
catch_discover_tests(sds_surface_tests PROPERTIES LABELS surface)

# A sample surface run directory (PLY binary and ASCII, OBJ, PNG, 3D VTU) read back by our own
# Python reader and by Blender.
add_executable(sds_surface_sample sample.cpp)
target_link_libraries(sds_surface_sample PRIVATE sds_surface_io sds_io)
add_test(NAME surface/python-readback
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_surface.py
                 $<TARGET_FILE:sds_surface_sample> ${CMAKE_CURRENT_BINARY_DIR}/surface-sample-py)
set_tests_properties(surface/python-readback PROPERTIES LABELS surface)

# Blender is installed by scripts/deps.sh; only a machine without it skips (CTest "Skipped").
find_program(SDS_BLENDER blender)
if(SDS_BLENDER)
  add_test(NAME surface/blender-readback
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_surface.py
                   $<TARGET_FILE:sds_surface_sample> ${CMAKE_CURRENT_BINARY_DIR}/surface-sample-blender
                   --blender ${SDS_BLENDER} ${CMAKE_CURRENT_SOURCE_DIR}/blender_read_ply.py)
else()
  add_test(NAME surface/blender-readback
           COMMAND ${CMAKE_COMMAND} -E echo "skipped: blender was not found when configuring (scripts/deps.sh installs it)")
  set_tests_properties(surface/blender-readback PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
endif()
set_tests_properties(surface/blender-readback PROPERTIES LABELS surface TIMEOUT 300)

# Collision detection benchmark (20,000 tetrahedra): scripts/bench-collision3d.sh; never run by CTest.
add_executable(sds_bench_collision3d bench_collision3d.cpp)
target_link_libraries(sds_bench_collision3d PRIVATE sds_collision)

# Per-frame surface output benchmark (build + PLY/OBJ/PNG at 10^3..10^5 cells); never run by CTest.
add_executable(sds_bench_surface bench_surface.cpp)
target_link_libraries(sds_bench_surface PRIVATE sds_surface_io sds_io)
