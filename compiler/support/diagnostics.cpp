#include "support/diagnostics.h"

#include <algorithm>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

namespace sds {

void internal_error(const char* file, int line, const std::string& what) {
  throw InternalError(std::string(file) + ":" + std::to_string(line) + ": " + what);
}

size_t Diagnostics::add(Severity s, SourceRange r, std::string msg) {
  if (diags_.size() >= kHardCap) {
    dropped_ = true;
    if (s == Severity::Error) ++errors_;
    return SIZE_MAX;
  }
  diags_.push_back(Diagnostic{s, r, std::move(msg), {}});
  if (s == Severity::Error) ++errors_;
  return diags_.size() - 1;
}

size_t Diagnostics::error(SourceRange r, std::string msg) { return add(Severity::Error, r, std::move(msg)); }
size_t Diagnostics::warning(SourceRange r, std::string msg) { return add(Severity::Warning, r, std::move(msg)); }
void Diagnostics::note(size_t d, SourceRange r, std::string msg) {
  if (d < diags_.size()) diags_[d].notes.push_back(DiagNote{r, std::move(msg)});
}

std::vector<Diagnostic> Diagnostics::sorted() const {
  std::vector<Diagnostic> out = diags_;
  auto key = [](const Diagnostic& d) {
    return std::make_tuple(d.range.file, d.range.begin.line, d.range.begin.col, d.message);
  };
  std::stable_sort(out.begin(), out.end(), [&](const Diagnostic& a, const Diagnostic& b) { return key(a) < key(b); });
  out.erase(std::unique(out.begin(), out.end(),
                        [&](const Diagnostic& a, const Diagnostic& b) {
                          return key(a) == key(b) && a.severity == b.severity;
                        }),
            out.end());
  return out;
}

namespace {
const char* severity_name(Severity s) {
  switch (s) {
    case Severity::Error: return "error";
    case Severity::Warning: return "warning";
    case Severity::Note: return "note";
  }
  return "error";
}

// Byte offset in `line` of the code point at 1-based column `col`.
size_t byte_of_col(std::string_view line, int32_t col) {
  size_t cp = 1;
  for (size_t i = 0; i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) continue;
    if (static_cast<int32_t>(cp) == col) return i;
    ++cp;
  }
  return line.size();
}

void render_one(std::ostream& os, const SourceManager& sm, Severity sev, const SourceRange& r,
                const std::string& msg, bool color) {
  const char* bold = color ? "\033[1m" : "";
  const char* reset = color ? "\033[0m" : "";
  const char* sevc = !color ? "" : sev == Severity::Error ? "\033[1;31m" : sev == Severity::Warning ? "\033[1;35m" : "\033[1;36m";
  os << bold;
  if (r.file != kNoFile) {
    os << sm.file(r.file).path;
    if (r.begin.line > 0) os << ':' << r.begin.line << ':' << r.begin.col;
    os << ": ";
  } else {
    os << "sdsc: ";
  }
  os << reset << sevc << severity_name(sev) << ':' << reset << bold << ' ' << msg << reset << '\n';
  if (r.file == kNoFile || r.begin.line <= 0) return;
  std::string_view line = sm.file(r.file).line(r.begin.line);
  if (line.size() > 400) return;  // a caret under a minified line helps nobody
  os << line << '\n';
  size_t b = byte_of_col(line, r.begin.col);
  size_t e = r.end.line == r.begin.line ? byte_of_col(line, r.end.col) : line.size();
  if (e <= b) e = b + 1;
  std::string caret;
  for (size_t i = 0; i < b && i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) continue;
    caret += line[i] == '\t' ? '\t' : ' ';
  }
  const char* green = color ? "\033[1;32m" : "";
  caret += green;
  caret += '^';
  size_t cps = utf8_length(line.substr(std::min(b, line.size()), e > b ? e - b : 0));
  for (size_t i = 1; i < cps; ++i) caret += '~';
  caret += reset;
  os << caret << '\n';
}
}  // namespace

std::string Diagnostics::render_text(const RenderOptions& opt) const {
  std::ostringstream os;
  size_t shown = 0;
  std::vector<Diagnostic> all = sorted();
  // Errors not shown: the distinct stored ones past the limit, plus those
  // counted but not stored (past the hard cap). Repeats count once.
  size_t stored = 0, distinct = 0;
  for (const Diagnostic& d : diags_) stored += d.severity == Severity::Error;
  for (const Diagnostic& d : all) distinct += d.severity == Severity::Error;
  for (const Diagnostic& d : all) {
    if (d.severity == Severity::Error && opt.error_limit && shown == opt.error_limit) {
      os << "sdsc: note: " << distinct - shown + (errors_ - stored) << " more errors not shown (--error-limit)\n";
      break;
    }
    if (d.severity == Severity::Error) ++shown;
    render_one(os, sm_, d.severity, d.range, d.message, opt.color);
    for (const DiagNote& n : d.notes) render_one(os, sm_, Severity::Note, n.range, n.message, opt.color);
  }
  if (dropped_ && (!opt.error_limit || shown < opt.error_limit))
    os << "sdsc: note: stopped storing diagnostics after " << kHardCap << "\n";
  return os.str();
}

std::string Diagnostics::render_json() const {
  auto range_json = [&](const SourceRange& r) {
    nlohmann::json j;
    j["file"] = r.file == kNoFile ? "" : sm_.file(r.file).path;
    j["line"] = r.begin.line;
    j["column"] = r.begin.col;
    j["end_line"] = r.end.line;
    j["end_column"] = r.end.col;
    return j;
  };
  nlohmann::json arr = nlohmann::json::array();
  for (const Diagnostic& d : sorted()) {
    nlohmann::json j = range_json(d.range);
    j["severity"] = severity_name(d.severity);
    j["message"] = d.message;
    j["notes"] = nlohmann::json::array();
    for (const DiagNote& n : d.notes) {
      nlohmann::json nj = range_json(n.range);
      nj["message"] = n.message;
      j["notes"].push_back(nj);
    }
    arr.push_back(j);
  }
  nlohmann::json root;
  root["diagnostics"] = arr;
  root["errors"] = errors_;
  return root.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest_name(const std::string& name, const std::vector<std::string>& candidates) {
  // Close enough: at most a third of the name's letters differ (and at least one allowed).
  size_t allowed = std::max<size_t>(1, name.size() / 3);
  // Nobody misspells a 100-letter name, and the distance is quadratic in length:
  // a megabyte-long name must not take hours to find no suggestion.
  if (name.size() > 64) return std::string();
  std::string best;
  size_t best_d = SIZE_MAX;
  for (const std::string& c : candidates) {
    if (c == name) continue;
    // The distance is at least the difference in length: skip hopeless ones cheaply.
    size_t gap = c.size() > name.size() ? c.size() - name.size() : name.size() - c.size();
    if (gap > allowed || gap >= best_d) continue;
    size_t d = edit_distance(name, c);
    if (d < best_d) { best_d = d; best = c; }
  }
  return best_d <= allowed ? best : std::string();
}

}  // namespace sds
