# Benchmarks are run by scripts/bench-check.sh, never by CTest. CTest only runs a
# smoke test: a small generated genome (500 lines) must check with no
# diagnostic at all. Nothing here is timed.
add_test(NAME bench/check-smoke
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/smoke_check.py ${SDSC}
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke.genome 500)
set_tests_properties(bench/check-smoke PROPERTIES LABELS bench-smoke)
