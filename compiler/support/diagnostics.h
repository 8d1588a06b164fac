// The one diagnostics engine: collects user-facing errors, warnings and notes
// from every stage and renders them as text (with source line and caret) or JSON.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "support/source.h"

namespace sds {

enum class Severity { Note, Warning, Error };

struct DiagNote {
  SourceRange range;
  std::string message;
};

struct Diagnostic {
  Severity severity = Severity::Error;
  SourceRange range;  // may have a file but no position (line 0)
  std::string message;
  std::vector<DiagNote> notes;
};

// A bug in sdsc, never the user's fault. Thrown by SDS_CHECK; the driver turns it
// into an "internal error" report. No input may ever produce one.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void internal_error(const char* file, int line, const std::string& what);
#define SDS_CHECK(cond, msg) \
  do { if (!(cond)) ::sds::internal_error(__FILE__, __LINE__, (msg)); } while (0)

struct RenderOptions {
  bool color = false;
  size_t error_limit = 0;  // 0: report every error
};

class Diagnostics {
 public:
  explicit Diagnostics(const SourceManager& sm) : sm_(sm) {}

  // Adds a diagnostic; returns its index so notes can be attached.
  size_t error(SourceRange r, std::string msg);
  size_t warning(SourceRange r, std::string msg);
  void note(size_t diag, SourceRange r, std::string msg);

  size_t error_count() const { return errors_; }
  bool has_errors() const { return errors_ > 0; }
  // Past this many stored errors the engine stops storing (a flood of garbage
  // input must not exhaust memory); stages may poll it to stop early.
  static constexpr size_t kHardCap = 10000;
  bool saturated() const { return diags_.size() >= kHardCap; }

  // Sorted by (file load order, position); exact repeats removed.
  std::vector<Diagnostic> sorted() const;
  std::string render_text(const RenderOptions& opt = {}) const;
  std::string render_json() const;
  const SourceManager& sources() const { return sm_; }

 private:
  size_t add(Severity s, SourceRange r, std::string msg);
  const SourceManager& sm_;
  std::vector<Diagnostic> diags_;
  size_t errors_ = 0;
  bool dropped_ = false;
};

// Edit distance used for "did you mean" suggestions.
size_t edit_distance(const std::string& a, const std::string& b);
// The closest candidate to `name`, or "" when none is close enough.
std::string closest_name(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace sds
