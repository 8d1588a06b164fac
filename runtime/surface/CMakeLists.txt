# surface/: the organism's boundary surface in 3D — extraction from the tetrahedra, Loop
# subdivision, topology checks (spec §7 .ply/.obj frames). Plain arrays in, no complex.
add_library(sds_surface surface.cpp)
target_include_directories(sds_surface PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(sds_surface PUBLIC cxx_std_20)

# The frame outputs of the surface (PLY/OBJ/PNG through sds_io): a separate target, so the
# geometry links no writer.
add_library(sds_surface_io output.cpp)
target_link_libraries(sds_surface_io PUBLIC sds_surface sds_io)
