// stats.csv: a header row of caller-given column names, then one row of numbers per written step
// (step, time, cells, simplices, protein totals, mean radius, elastic energy, ...).
#pragma once

#include "io/result.h"

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace sds::io {

// Every append rewrites the whole file atomically (temporary + fsync + rename), so a reader or a
// killed run sees whole rows only: a torn last line cannot happen. The cost is the file's size
// per append, small for the rows a run writes (one per written frame).
class StatsCsv {
 public:
  StatsCsv(std::filesystem::path path, std::vector<std::string> columns);

  // Writes the header alone (so the file exists before the first row); optional.
  Result write_header();
  // Appends one row; values.size() must equal the number of columns. Numbers are written in
  // the shortest form that reads back exactly. If the rewrite fails the row is kept in memory,
  // so the next successful append writes it too.
  Result append(std::span<const double> values);
  Result append(std::initializer_list<double> values) { return append(std::span(values.begin(), values.size())); }

  const std::filesystem::path& path() const { return path_; }
  const std::string& text() const { return text_; }
  std::size_t rows() const { return rows_; }

 private:
  std::filesystem::path path_;
  std::size_t columns_;
  std::string text_;  // the file's whole contents
  std::size_t rows_ = 0;
};

// A CSV field: quoted (with "" for ") when it holds a comma, quote or line break.
std::string csv_field(const std::string& s);

}  // namespace sds::io
