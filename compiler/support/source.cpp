#include "support/source.h"

namespace sds {

namespace {
// Length of the valid UTF-8 sequence starting at s[i], or 0 if invalid.
size_t utf8_seq_len(const std::string& s, size_t i) {
  auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  unsigned char c = b(i);
  if (c < 0x80) return 1;
  size_t n;
  uint32_t cp;
  if (c >= 0xC2 && c <= 0xDF) { n = 2; cp = c & 0x1F; }
  else if (c >= 0xE0 && c <= 0xEF) { n = 3; cp = c & 0x0F; }
  else if (c >= 0xF0 && c <= 0xF4) { n = 4; cp = c & 0x07; }
  else return 0;
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF))) return 0;
  if (cp >= 0xD800 && cp <= 0xDFFF) return 0;  // surrogates are not scalar values
  return n;
}
}  // namespace

size_t repair_utf8(std::string& text) {
  size_t first_bad = std::string::npos;
  std::string out;
  size_t i = 0, copied = 0;
  while (i < text.size()) {
    size_t n = utf8_seq_len(text, i);
    if (n > 0) { i += n; continue; }
    if (first_bad == std::string::npos) first_bad = i;
    out.append(text, copied, i - copied);
    out += "\xEF\xBF\xBD";
    ++i;
    copied = i;
  }
  if (first_bad != std::string::npos) {
    out.append(text, copied, std::string::npos);
    text.swap(out);
  }
  return first_bad;
}

size_t utf8_length(std::string_view s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string_view SourceFile::line(int32_t l) const {
  if (l < 1 || static_cast<size_t>(l) > line_starts.size()) return {};
  size_t b = line_starts[static_cast<size_t>(l - 1)];
  size_t e = text.find('\n', b);
  if (e == std::string::npos) e = text.size();
  if (e > b && text[e - 1] == '\r') --e;
  return std::string_view(text).substr(b, e - b);
}

FileId SourceManager::add(std::string path, std::string text, SourcePos* bad_utf8) {
  auto f = std::make_unique<SourceFile>();
  f->path = std::move(path);
  size_t bad = repair_utf8(text);
  f->text = std::move(text);
  f->line_starts.push_back(0);
  for (size_t i = 0; i < f->text.size(); ++i)
    if (f->text[i] == '\n') f->line_starts.push_back(i + 1);
  if (bad_utf8) {
    *bad_utf8 = {};
    if (bad != std::string::npos) {
      size_t line = 0;
      while (line + 1 < f->line_starts.size() && f->line_starts[line + 1] <= bad) ++line;
      size_t start = f->line_starts[line];
      bad_utf8->line = static_cast<int32_t>(line + 1);
      bad_utf8->col = static_cast<int32_t>(utf8_length(std::string_view(f->text).substr(start, bad - start)) + 1);
    }
  }
  files_.push_back(std::move(f));
  return static_cast<FileId>(files_.size() - 1);
}

}  // namespace sds
