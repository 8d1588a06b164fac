# io/: output writers (VTU + PVD series, SVG/PNG pictures, stats.csv), all written atomically.
# Self-contained: needs only pkg-config's cairo (libcairo2-dev); knows nothing of the simulation
# (its input is io::Frame), so it links no other SDS target.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SDS_CAIRO REQUIRED IMPORTED_TARGET cairo)

add_library(sds_io
  atomic_file.cpp colormap.cpp frame.cpp picture.cpp png.cpp pvd.cpp regions.cpp series.cpp stats_csv.cpp
  text.cpp vtu.cpp)
# Headers are included as "io/...", like the rest of the runtime.
target_include_directories(sds_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(sds_io PUBLIC cxx_std_20)
target_link_libraries(sds_io PRIVATE PkgConfig::SDS_CAIRO)
# 3D surface frames (io/surface_frame.h): PLY, OBJ and the rasterised PNG preview.
target_sources(sds_io PRIVATE surface_frame.cpp ply.cpp obj.cpp surface_png.cpp)
