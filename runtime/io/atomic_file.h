// Atomic file replacement: write NAME.tmp.<pid> in the same directory, fsync, rename over NAME.
// A reader (or a killed run) sees the old file or the complete new one, never a torn one.
#pragma once

#include "io/result.h"

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace sds::io {

// One replacement in progress. Writes are buffered; the first error is sticky and is what
// commit() returns. If the object dies without a successful commit() the temporary is removed.
class AtomicFile {
 public:
  AtomicFile() = default;
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  Result open(const std::filesystem::path& target);
  Result write(const void* data, std::size_t size);
  Result write(std::string_view text) { return write(text.data(), text.size()); }
  Result commit();  // flush, fsync, close, rename over the target, fsync the directory
  void abort();     // close and remove the temporary; the target is untouched

  const Result& status() const { return status_; }  // the first error so far
  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return temp_; }

 private:
  Result flush();
  Result fail(const std::string& what, int err);

  std::filesystem::path target_, temp_;
  int fd_ = -1;
  std::string buffer_;
  Result status_ = Result::success();
};

// The whole file in one call.
Result write_file_atomically(const std::filesystem::path& target, std::string_view contents);

}  // namespace sds::io
