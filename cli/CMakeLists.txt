add_executable(sdsc sdsc.cpp)
target_link_libraries(sdsc PRIVATE sds_driver CLI11::CLI11)
target_compile_definitions(sdsc PRIVATE
  SDS_VERSION="${PROJECT_VERSION}"
  SDS_SOURCE_STDLIB_DIR="${PROJECT_SOURCE_DIR}/stdlib")
install(TARGETS sdsc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
