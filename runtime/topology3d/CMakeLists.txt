# topology3d/: tetrahedral complexes — 3D embryos (TetGen), division, bistellar flips, movement,
# death and quality maintenance (issue 5). See topology3d.h and embryo3d.h.
find_path(TETGEN_INCLUDE_DIR tetgen.h)
find_library(TETGEN_LIBRARY tet)
if(NOT TETGEN_INCLUDE_DIR OR NOT TETGEN_LIBRARY)
  message(FATAL_ERROR "TetGen not found: install libtet1.5-dev (scripts/deps.sh)")
endif()

add_library(sds_topology3d flip.cpp space.cpp divide.cpp death.cpp embryo3d.cpp)
target_include_directories(sds_topology3d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(sds_topology3d PRIVATE ${TETGEN_INCLUDE_DIR})
target_link_libraries(sds_topology3d PUBLIC sds_complex PRIVATE ${TETGEN_LIBRARY})
