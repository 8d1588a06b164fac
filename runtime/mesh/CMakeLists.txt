# mesh/: initial embryos — structured test meshes (embryo.cpp), outlines (outline.cpp) and
# quality embryos filled by CGAL's constrained Delaunay mesher (fill.cpp; CGAL stays private).
find_package(CGAL REQUIRED)
add_library(sds_mesh embryo.cpp outline.cpp fill.cpp)
target_link_libraries(sds_mesh PUBLIC sds_complex sds_topology PRIVATE CGAL::CGAL)
# CGAL's debug checks cost a lot at 10^6 cells; the exact predicates stay on.
target_compile_definitions(sds_mesh PRIVATE CGAL_NDEBUG)
