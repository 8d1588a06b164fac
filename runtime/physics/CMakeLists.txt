# physics/: springs, area/volume preservation, damping, active forces (spec §5 step 5).
add_library(sds_physics physics.cpp)
target_include_directories(sds_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
