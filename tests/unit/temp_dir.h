// A fresh directory under the system temp dir, removed at the end of a test.
#pragma once
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace sds_test {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    std::filesystem::path base = std::filesystem::temp_directory_path();
    for (int i = 0; i < 100; ++i) {
      std::filesystem::path p = base / ("sds-unit-" + std::to_string(rd()) + "-" + std::to_string(i));
      if (std::filesystem::create_directory(p)) {
        // Canonical, so paths compare equal to what the resolver returns.
        path_ = std::filesystem::canonical(p);
        return;
      }
    }
    throw std::runtime_error("cannot create a temp directory");
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string str(const std::string& rel = "") const { return rel.empty() ? path_.string() : (path_ / rel).string(); }

  // Writes `text` to `rel` (creating parent directories); returns the full path.
  std::string write(const std::string& rel, const std::string& text) const {
    std::filesystem::path p = path_ / rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

}  // namespace sds_test
