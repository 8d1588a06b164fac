#include "io/stats_csv.h"

#include "io/atomic_file.h"
#include "io/text.h"

namespace sds::io {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

StatsCsv::StatsCsv(std::filesystem::path path, std::vector<std::string> columns)
    : path_(std::move(path)), columns_(columns.size()) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) text_ += ',';
    text_ += csv_field(columns[i]);
  }
  text_ += '\n';
}

Result StatsCsv::write_header() {
  if (rows_ != 0) return Result::failure("cannot write the header of '" + path_.string() + "': it has rows");
  return write_file_atomically(path_, text_);
}

Result StatsCsv::append(std::span<const double> values) {
  if (values.size() != columns_)
    return Result::failure("cannot append to '" + path_.string() + "': a row of " + std::to_string(values.size()) +
                           " values for " + std::to_string(columns_) + " columns");
  try {
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i) text_ += ',';
      append_number(text_, values[i]);
    }
    text_ += '\n';
    ++rows_;
  } catch (const std::exception& e) {
    return Result::failure("cannot append to '" + path_.string() + "': " + e.what());
  }
  return write_file_atomically(path_, text_);
}

}  // namespace sds::io
