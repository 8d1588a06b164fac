# topology/: 2D flips, division, death, movement by edge exchange, balancing, maintenance.
add_library(sds_topology flip.cpp divide.cpp death.cpp maintain.cpp)
target_link_libraries(sds_topology PUBLIC sds_complex)
