// Source files and positions: every genome the compiler reads, held once, with
// 1-based line/column positions (columns count Unicode code points).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sds {

using FileId = int32_t;
constexpr FileId kNoFile = -1;

struct SourcePos {
  int32_t line = 0;  // 1-based; 0 means "no position"
  int32_t col = 0;   // 1-based, in code points
  friend bool operator<(SourcePos a, SourcePos b) {
    return a.line != b.line ? a.line < b.line : a.col < b.col;
  }
  friend bool operator==(SourcePos a, SourcePos b) { return a.line == b.line && a.col == b.col; }
};

// A half-open range [begin, end) within one file.
struct SourceRange {
  FileId file = kNoFile;
  SourcePos begin, end;
  bool valid() const { return file != kNoFile && begin.line > 0; }
};

struct SourceFile {
  std::string path;     // as the user or the import resolver named it
  std::string text;     // valid UTF-8 (invalid bytes replaced by U+FFFD on load)
  std::vector<size_t> line_starts;  // byte offset of each line
  std::string_view line(int32_t line) const;  // without the newline
};

// Owns every loaded file; FileIds index into it and stay valid.
class SourceManager {
 public:
  // Adds text under a path; invalid UTF-8 is repaired and the first bad byte's
  // position is returned in *bad_utf8 (line 0 if none).
  FileId add(std::string path, std::string text, SourcePos* bad_utf8 = nullptr);
  const SourceFile& file(FileId id) const { return *files_.at(static_cast<size_t>(id)); }
  size_t size() const { return files_.size(); }

 private:
  std::vector<std::unique_ptr<SourceFile>> files_;
};

// Replaces invalid UTF-8 sequences by U+FFFD; returns the byte offset of the
// first invalid sequence, or npos.
size_t repair_utf8(std::string& text);
// Number of code points in a UTF-8 string.
size_t utf8_length(std::string_view s);

}  // namespace sds
