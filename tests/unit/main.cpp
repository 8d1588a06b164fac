// The one Catch2 main for sds_unit_tests; every other file in tests/unit/ only
// holds test cases.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
