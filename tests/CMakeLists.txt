# Tests by kind, each a CTest label: unit (Catch2), golden (emit output),
# errors (genomes with inline expectations), e2e (sdsc runs), arch (layering).
find_package(Catch2 REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(Catch)

set(SDSC $<TARGET_FILE:sdsc>)

# --- unit tests ---
file(GLOB SDS_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
if(SDS_UNIT_SOURCES)
  add_executable(sds_unit_tests ${SDS_UNIT_SOURCES})
  target_link_libraries(sds_unit_tests PRIVATE sds_driver Catch2::Catch2)
  target_compile_definitions(sds_unit_tests PRIVATE SDS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}")
  catch_discover_tests(sds_unit_tests PROPERTIES LABELS unit)
endif()

# --- golden AST tests: every X.genome under golden/ast with an X.ast beside it ---
file(GLOB_RECURSE SDS_GOLDEN_AST CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden/ast/*.ast)
foreach(golden ${SDS_GOLDEN_AST})
  string(REGEX REPLACE "\\.ast$" ".genome" genome ${golden})
  file(RELATIVE_PATH name ${CMAKE_CURRENT_SOURCE_DIR}/golden ${golden})
  add_test(NAME golden/${name} COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/golden.py
           ${SDSC} ${golden} ${genome} emit --ast)
  set_tests_properties(golden/${name} PROPERTIES LABELS golden)
endforeach()

# --- golden diagnostics: the rendered text (source line, caret) of `sdsc check`;
# every X.genome under golden/diagnostics with an X.stderr beside it ---
file(GLOB_RECURSE SDS_GOLDEN_DIAG CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden/diagnostics/*.stderr)
foreach(golden ${SDS_GOLDEN_DIAG})
  string(REGEX REPLACE "\\.stderr$" ".genome" genome ${golden})
  file(RELATIVE_PATH name ${CMAKE_CURRENT_SOURCE_DIR}/golden ${golden})
  add_test(NAME golden/${name} COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/golden.py
           ${SDSC} ${golden} ${genome} --stderr check --color=never --error-limit=0)
  set_tests_properties(golden/${name} PROPERTIES LABELS golden)
endforeach()

# --- error tests: genomes with `// expect error L:C text` ---
file(GLOB_RECURSE SDS_ERROR_GENOMES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/errors/*.genome)
foreach(genome ${SDS_ERROR_GENOMES})
  if(genome MATCHES "/lib/|/imports/")  # helper files imported by a test, not tests
    continue()
  endif()
  file(RELATIVE_PATH name ${CMAKE_CURRENT_SOURCE_DIR} ${genome})
  add_test(NAME ${name} COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/expect_diagnostics.py
           ${SDSC} ${genome})
  set_tests_properties(${name} PROPERTIES LABELS errors)
endforeach()

# --- every example and stdlib module checks cleanly ---
file(GLOB SDS_EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.genome)
file(GLOB SDS_STDLIB CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stdlib/std/*.genome)
foreach(genome ${SDS_EXAMPLES} ${SDS_STDLIB})
  file(RELATIVE_PATH name ${PROJECT_SOURCE_DIR} ${genome})
  add_test(NAME check/${name} COMMAND ${SDSC} check ${genome})
  set_tests_properties(check/${name} PROPERTIES LABELS e2e)
endforeach()

# --- e2e CLI tests (shell scripts run with the sdsc path) ---
file(GLOB SDS_E2E CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.sh)
foreach(script ${SDS_E2E})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME e2e/${name} COMMAND bash ${script} ${SDSC} ${CMAKE_CURRENT_BINARY_DIR}/e2e-${name})
  set_tests_properties(e2e/${name} PROPERTIES LABELS e2e)
endforeach()

# --- architecture: dependencies point one way ---
add_test(NAME arch/layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/arch/check_layering.cmake)
set_tests_properties(arch/layering PROPERTIES LABELS arch)

# fuzz/: the corpus replay test always; the libFuzzer target with SDS_FUZZ.
add_subdirectory(fuzz)
add_subdirectory(bench)
# ... and the check does catch a violation (a fixture tree with three of them).
add_test(NAME arch/layering-detects COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/arch/fixture_bad
         -P ${CMAKE_CURRENT_SOURCE_DIR}/arch/check_layering.cmake)
set_tests_properties(arch/layering-detects PROPERTIES LABELS arch WILL_FAIL TRUE)

# --- kernel tests: lowering semantics, interpreter vs JIT equivalence ---
file(GLOB SDS_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*.cpp)
add_executable(sds_kernel_tests ${SDS_KERNEL_SOURCES})
target_link_libraries(sds_kernel_tests PRIVATE sds_driver Catch2::Catch2)
target_compile_definitions(sds_kernel_tests PRIVATE SDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(sds_kernel_tests PROPERTIES LABELS kernel)

# --- golden kernel IR tests: every X.genome under golden/ir with an X.ir beside it ---
file(GLOB_RECURSE SDS_GOLDEN_IR CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden/ir/*.ir)
foreach(golden ${SDS_GOLDEN_IR})
  string(REGEX REPLACE "\\.ir$" ".genome" genome ${golden})
  file(RELATIVE_PATH name ${CMAKE_CURRENT_SOURCE_DIR}/golden ${golden})
  add_test(NAME golden/${name} COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/golden.py
           ${SDSC} ${golden} ${genome} emit --ir)
  set_tests_properties(golden/${name} PROPERTIES LABELS golden)
endforeach()

# --- runtime tests: the complex, 2D topology, property tests (validate() after every op) ---
file(GLOB SDS_RUNTIME_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*.cpp)
add_executable(sds_runtime_tests ${SDS_RUNTIME_TEST_SOURCES})
target_link_libraries(sds_runtime_tests PRIVATE sds_topology sds_mesh sds_sim Catch2::Catch2)
catch_discover_tests(sds_runtime_tests PROPERTIES LABELS runtime)
# 2D division throughput benchmark (not a test): build/tests/sds_bench_divide2d [repeats].
add_executable(sds_bench_divide2d ${CMAKE_CURRENT_SOURCE_DIR}/runtime/bench/bench_divide2d.cpp)
target_link_libraries(sds_bench_divide2d PRIVATE sds_topology sds_mesh)

# --- simulation tests: diffusion and physics on small structured meshes ---
file(GLOB SDS_SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_executable(sds_sim_tests ${SDS_SIM_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/collision/alloc_count.cpp)
target_link_libraries(sds_sim_tests PRIVATE sds_sim sds_mesh Catch2::Catch2)
catch_discover_tests(sds_sim_tests PROPERTIES LABELS sim)

# --- io tests: output writers (VTU/PVD/SVG/PNG/CSV) parsed back; atomic writes under failure ---
if(TARGET sds_io)
  file(GLOB SDS_IO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*_test.cpp)
  add_executable(sds_io_tests ${CMAKE_CURRENT_SOURCE_DIR}/io/main.cpp ${SDS_IO_TEST_SOURCES})
  target_link_libraries(sds_io_tests PRIVATE sds_io Catch2::Catch2)
  catch_discover_tests(sds_io_tests PROPERTIES LABELS io)
  # A sample run directory written by the library, read back by python's xml.etree and csv.
  add_executable(sds_io_sample ${CMAKE_CURRENT_SOURCE_DIR}/io/sample.cpp)
  target_link_libraries(sds_io_sample PRIVATE sds_io)
  add_test(NAME io/python-readback COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/io/check_outputs.py
           $<TARGET_FILE:sds_io_sample> ${CMAKE_CURRENT_BINARY_DIR}/io-sample)
  set_tests_properties(io/python-readback PROPERTIES LABELS io)
endif()

# --- collision tests: spatial-hash detection vs an O(n²) reference, response, determinism ---
add_executable(sds_collision_tests ${CMAKE_CURRENT_SOURCE_DIR}/collision/main.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/collision/collision_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/collision/alloc_count.cpp)
target_link_libraries(sds_collision_tests PRIVATE sds_collision sds_sim Catch2::Catch2)
catch_discover_tests(sds_collision_tests PROPERTIES LABELS collision)
# ... and through the real Simulation: two lobes pushed together (with and without the response),
# valence and shape under random divisions (tests/collision/sim_*.cpp).
file(GLOB SDS_TOPO_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/collision/sim_*.cpp)
add_executable(sds_topology_sim_tests ${CMAKE_CURRENT_SOURCE_DIR}/collision/main.cpp ${SDS_TOPO_SIM_SOURCES})
target_link_libraries(sds_topology_sim_tests PRIVATE sds_sim sds_mesh Catch2::Catch2)
catch_discover_tests(sds_topology_sim_tests PROPERTIES LABELS collision)

# --- 3D topology (runtime3d/), 3D physics/collision/surfaces (surface/), stdlib outcomes (stdlib/) ---
add_subdirectory(runtime3d)
add_subdirectory(surface)
add_subdirectory(stdlib)
add_subdirectory(sim3d)  # the 3D step (label sim3d)
