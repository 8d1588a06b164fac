# collision/: spatial-hash collision detection and penetration-depth response in 2D
# (collision.h) and 3D (collision3d.h) (spec §5 step 5); plain arrays in, no complex dependency.
add_library(sds_collision collision.cpp collision3d.cpp)
target_include_directories(sds_collision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(sds_collision PUBLIC cxx_std_20)
target_link_libraries(sds_collision PUBLIC sds_surface)  # the 3D boundary faces (surface/surface.h)
