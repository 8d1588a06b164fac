// The outcome of an output operation: success, or a message that names the file and the reason.
// Output writers never throw past their API; every failure comes back as a Result.
#pragma once

#include <filesystem>
#include <string>
#include <utility>

namespace sds::io {

class [[nodiscard]] Result {
 public:
  static Result success() { return Result(); }
  static Result failure(std::string message) { return Result(std::move(message)); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const std::string& message() const { return message_; }  // empty when ok()

 private:
  Result() = default;
  explicit Result(std::string message) : ok_(false), message_(std::move(message)) {}
  bool ok_ = true;
  std::string message_;
};

// "cannot <what> '<file>': <strerror(err)>", the form of every I/O failure message.
Result io_failure(const std::filesystem::path& file, const std::string& what, int err);

}  // namespace sds::io
