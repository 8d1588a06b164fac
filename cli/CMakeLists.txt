# sds_app: what joins the two worlds (a checked genome -> a running
# simulation and its outputs); sdsc and the step benchmark use it.
add_library(sds_app STATIC run.cpp embryo.cpp)
target_include_directories(sds_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sds_app PUBLIC sds_driver sds_sim sds_mesh sds_io)
target_link_libraries(sds_app PUBLIC sds_surface_io)  # --- 3D --- surfaces (ply, obj, png)

add_executable(sdsc sdsc.cpp)
target_link_libraries(sdsc PRIVATE sds_app CLI11::CLI11)
# The installed sdsc finds the installed stdlib relative to its own directory, so an
# install prefix can move (cmake --install --prefix P) and custom BINDIR/DATADIR still agree.
file(RELATIVE_PATH SDS_STDLIB_FROM_BIN ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${SDS_STDLIB_INSTALL_DIR})
target_compile_definitions(sdsc PRIVATE
  SDS_VERSION="${PROJECT_VERSION}"
  SDS_STDLIB_FROM_BIN="${SDS_STDLIB_FROM_BIN}"
  SDS_SOURCE_STDLIB_DIR="${PROJECT_SOURCE_DIR}/stdlib"
  SDS_BUILD_BIN_DIR="${CMAKE_CURRENT_BINARY_DIR}")  # the source stdlib is for this build-tree binary only
install(TARGETS sdsc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
