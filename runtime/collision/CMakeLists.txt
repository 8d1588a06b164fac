# collision/: spatial-hash collision detection and penetration-depth response in 2D
# (spec §5 step 5); plain arrays in, no complex dependency.
add_library(sds_collision collision.cpp)
target_include_directories(sds_collision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(sds_collision PUBLIC cxx_std_20)
