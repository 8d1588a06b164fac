# diffusion/: juxtacrine diffusion and decay of proteins (spec §5 step 2), plain arrays in.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(sds_diffusion operator.cpp diffuse.cpp)
target_include_directories(sds_diffusion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(sds_diffusion PUBLIC Eigen3::Eigen)
