#include "io/atomic_file.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

namespace sds::io {

namespace {

constexpr std::size_t kBufferSize = 1 << 20;

// Writes all of [data, data+size), retrying short writes and EINTR. Returns 0 or an errno.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= std::size_t(n);
  }
  return 0;
}

// Makes the rename itself durable. A failure here cannot tear the file (the rename is
// atomic either way), so it is not reported.
void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

AtomicFile::~AtomicFile() { abort(); }

Result AtomicFile::fail(const std::string& what, int err) {
  if (status_) status_ = io_failure(temp_.empty() ? target_ : temp_, what, err);
  return status_;
}

Result AtomicFile::open(const std::filesystem::path& target) {
  abort();
  status_ = Result::success();
  target_ = target;
  temp_ = target;
  temp_ += ".tmp." + std::to_string(::getpid());
  fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int err = errno;
    status_ = io_failure(target_, "create a temporary file for", err);
    temp_.clear();
    return status_;
  }
  try {
    buffer_.reserve(kBufferSize);
  } catch (...) {
    return fail("allocate a write buffer for", ENOMEM);
  }
  return status_;
}

Result AtomicFile::flush() {
  if (!status_) return status_;
  if (fd_ < 0) return fail("write", EBADF);
  if (int err = write_all(fd_, buffer_.data(), buffer_.size())) return fail("write", err);
  buffer_.clear();
  return status_;
}

Result AtomicFile::write(const void* data, std::size_t size) {
  if (!status_) return status_;
  if (fd_ < 0) return fail("write", EBADF);
  const char* bytes = static_cast<const char*>(data);
  if (buffer_.size() + size <= kBufferSize) {
    buffer_.append(bytes, size);
    return status_;
  }
  if (Result r = flush(); !r) return r;
  if (size >= kBufferSize) {  // big arrays go straight to the file
    if (int err = write_all(fd_, bytes, size)) return fail("write", err);
  } else {
    buffer_.append(bytes, size);
  }
  return status_;
}

Result AtomicFile::commit() {
  if (Result r = flush(); !r) {
    abort();
    return r;
  }
  if (::fsync(fd_) != 0) {
    (void)fail("fsync", errno);
    abort();
    return status_;
  }
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    (void)fail("close", errno);
    abort();
    return status_;
  }
  if (::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    status_ = io_failure(target_, "replace", err);
    abort();
    return status_;
  }
  temp_.clear();
  sync_directory(target_.parent_path());
  return status_;
}

void AtomicFile::abort() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!temp_.empty()) {
    ::unlink(temp_.c_str());
    temp_.clear();
  }
  buffer_.clear();
}

Result write_file_atomically(const std::filesystem::path& target, std::string_view contents) {
  try {
    AtomicFile file;
    if (Result r = file.open(target); !r) return r;
    if (Result r = file.write(contents); !r) return r;
    return file.commit();
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + target.string() + "': " + e.what());
  }
}

}  // namespace sds::io
