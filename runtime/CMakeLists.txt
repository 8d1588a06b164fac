# The runtime: the organism's complex and the operations on it. Never links the compiler.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# complex/: cells, simplices, incidence, invariants (validate()).
add_library(sds_complex complex/complex.cpp complex/validate.cpp)
target_include_directories(sds_complex PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sds_complex PUBLIC Eigen3::Eigen)

# topology/: 2D flips, division, death, movement, balancing (own CMakeLists).
add_subdirectory(topology)
# mesh/: initial embryos — structured, and quality ones filled with CGAL (own CMakeLists).
add_subdirectory(mesh)

# diffusion/, physics/: plain-array libraries (no complex dependency), used by the step.
add_subdirectory(diffusion)
add_subdirectory(physics)
add_subdirectory(io)

# sim/: the organism and the step (kernel -> proteins -> growth -> actions -> physics -> mesh).
add_library(sds_sim sim/organism.cpp sim/simulation.cpp sim/adjacency.cpp sim/thread_pool.cpp
            sim/adjacency3d.cpp sim/step3d.cpp)  # --- 3D ---: adjacency3d, step3d
target_include_directories(sds_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sds_sim PUBLIC sds_complex sds_topology sds_diffusion sds_physics sds_collision PRIVATE pthread)
target_link_libraries(sds_sim PUBLIC sds_topology3d)  # --- 3D ---
add_subdirectory(collision)

# topology3d/: tetrahedral complexes — 3D embryos, division, bistellar flips, death, quality.
add_subdirectory(topology3d)
# surface/: the organism's boundary surface — extraction, smoothing, PLY/OBJ, previews.
add_subdirectory(surface)
