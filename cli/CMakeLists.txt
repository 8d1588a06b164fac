# sdsc: the one program that sees both worlds (compiler and runtime).
add_executable(sdsc sdsc.cpp run.cpp embryo.cpp)
target_link_libraries(sdsc PRIVATE sds_driver sds_sim sds_mesh sds_io CLI11::CLI11)
target_compile_definitions(sdsc PRIVATE
  SDS_VERSION="${PROJECT_VERSION}"
  SDS_SOURCE_STDLIB_DIR="${PROJECT_SOURCE_DIR}/stdlib")
install(TARGETS sdsc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
