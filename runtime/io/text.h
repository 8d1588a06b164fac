// Small text helpers shared by the writers: shortest round-trip numbers, XML escaping,
// base64 and zero-padded step names.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace sds::io {

// Shortest text that reads back to the same double ("0.1", "12", "nan", "inf").
void append_number(std::string& out, double v);
std::string number(double v);
// Fixed-point with `decimals` digits, for picture coordinates.
void append_fixed(std::string& out, double v, int decimals);

// Escapes & < > " ' for XML text and attribute values.
std::string xml_escape(std::string_view s);

// Appends the base64 encoding (RFC 4648, with padding) of [data, data+size).
void append_base64(std::string& out, const void* data, std::size_t size);

// "step_000120" for step 120 (more digits past 999999, never truncated).
std::string step_name(std::int64_t step);

}  // namespace sds::io
