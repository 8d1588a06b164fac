// The front-end fuzz entry, shared by the libFuzzer target and the replay test.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace sds::fuzz {

// Runs one input as a genome through the path `sdsc check` and `sdsc emit --ast`
// take (Driver on a big stack, AST printing, text and JSON diagnostics).
// Returns "" when sdsc would have behaved (exit 0 or 1), else what went wrong
// (an internal error, an exception, an inconsistent result).
std::string run_one(const uint8_t* data, size_t size);

}  // namespace sds::fuzz
