# cmake --install into PREFIX, then, from a directory outside the source and build trees'
# search paths, the installed sdsc checks and runs a genome that imports std.* and
# documents a module from the installed copy of the standard library.
# Usage: cmake -DBUILD_DIR=... -DPREFIX=... -DWORK=... -DSTDLIB_TESTS=... -P install_test.cmake
file(REMOVE_RECURSE ${PREFIX} ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}):\n${out}${err}")
endif()
set(sdsc ${PREFIX}/bin/sdsc)
foreach(f ${sdsc} ${PREFIX}/share/sds/stdlib/std/segments.genome ${PREFIX}/share/sds/stdlib/std/gradient.genome)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# A genome of one's own, in a directory of its own, using two stdlib modules.
file(COPY ${STDLIB_TESTS}/genomes/three_bands.genome DESTINATION ${WORK})
execute_process(COMMAND ${sdsc} check three_bands.genome WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed sdsc check failed (${rc}):\n${out}${err}")
endif()
execute_process(COMMAND ${sdsc} run three_bands.genome --steps 5 --out run --format csv WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK}/run/stats.csv)
  message(FATAL_ERROR "installed sdsc run failed (${rc}):\n${out}${err}")
endif()

# The module it found is the installed one (sdsc doc names the file it read).
execute_process(COMMAND ${sdsc} doc std.segments WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(REAL_PATH ${PREFIX}/share/sds/stdlib/std/segments.genome installed)
string(FIND "${out}" "(${installed})" at)
if(NOT rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "installed sdsc doc std.segments did not read ${installed} (${rc}):\n${out}${err}")
endif()
# Without its installed stdlib the installed sdsc finds no std.* at all (it must not fall
# back to the source tree it was built from).
file(RENAME ${PREFIX}/share/sds/stdlib ${PREFIX}/share/sds/stdlib.away)
execute_process(COMMAND ${sdsc} check three_bands.genome WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(RENAME ${PREFIX}/share/sds/stdlib.away ${PREFIX}/share/sds/stdlib)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "installed sdsc without its stdlib still checked std.* imports (${rc}):\n${out}${err}")
endif()
message(STATUS "installed sdsc checks, runs and documents std.* from ${PREFIX}")
