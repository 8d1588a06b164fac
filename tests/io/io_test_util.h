// Test helpers for the io writers: sample frames, a temp directory, and a minimal reader of the
// VTU files we write (XML head + appended raw or inline base64 arrays), so tests parse back.
#pragma once

#include "io/frame.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sds_io_test {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    for (int i = 0; i < 100; ++i) {
      fs::path p = fs::temp_directory_path() / ("sds-io-" + std::to_string(rd()) + "-" + std::to_string(i));
      if (fs::create_directory(p)) {
        path_ = p;
        return;
      }
    }
    throw std::runtime_error("cannot create a temp directory");
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Files in `dir` whose name contains ".tmp." (left-over temporaries).
inline int temporaries_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

// An nx x ny grid of cells (spacing 1), each square split into two positively oriented
// triangles; cells moved by up to `jitter` (keeping orientation for jitter < 0.25). Arrays:
// radius, "Bicoid" = exp(-x/4), "Hunchback" = y, "tissue" = i % 3.
inline sds::io::Frame grid_frame(int nx, int ny, double jitter = 0.0, std::int64_t step = 0, double time = 0.0) {
  sds::io::Frame f;
  f.dimensions = 2;
  f.step = step;
  f.time = time;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  sds::io::NamedArray bcd{"Bicoid", {}}, hb{"Hunchback", {}};
  sds::io::NamedIntArray tissue{"tissue", {}};
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      f.x.push_back(i + u(rng));
      f.y.push_back(j + u(rng));
      f.radius.push_back(0.5 + 0.01 * i);
      bcd.values.push_back(std::exp(-f.x.back() / 4));
      hb.values.push_back(f.y.back());
      tissue.values.push_back(std::int32_t(f.x.size() - 1) % 3);
    }
  auto id = [&](int i, int j) { return std::int32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      f.simplices.push_back({id(i, j), id(i + 1, j), id(i, j + 1), -1});
      f.simplices.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1), -1});
    }
  f.point_data = {bcd, hb};
  f.int_point_data = {tissue};
  return f;
}

// Two positively oriented tetrahedra sharing a face.
inline sds::io::Frame tet_frame() {
  sds::io::Frame f;
  f.dimensions = 3;
  f.step = 7;
  f.time = 0.35;
  f.x = {0, 1, 0, 0, 1};
  f.y = {0, 0, 1, 0, 1};
  f.z = {0, 0, 0, 1, 1};
  f.radius = {0.5, 0.5, 0.5, 0.5, 0.5};
  f.simplices = {{0, 1, 2, 3}, {1, 4, 2, 3}};
  f.point_data = {{"Dpp", {1, 2, 3, 4, 5}}};
  return f;
}

// Signed area (2D, z ignored) or signed volume (3D) of simplex `s` given 3-component points.
inline double signed_measure(const std::vector<double>& p, const std::int32_t* s, int dim) {
  auto at = [&](int k, int c) { return p[3 * std::size_t(s[k]) + c]; };
  if (dim == 2)
    return 0.5 * ((at(1, 0) - at(0, 0)) * (at(2, 1) - at(0, 1)) - (at(1, 1) - at(0, 1)) * (at(2, 0) - at(0, 0)));
  double a[3], b[3], c[3];
  for (int i = 0; i < 3; ++i) a[i] = at(1, i) - at(0, i), b[i] = at(2, i) - at(0, i), c[i] = at(3, i) - at(0, i);
  return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) /
         6.0;
}

// --- a minimal reader for the VTU files the writer produces ---

struct VtuArray {
  std::map<std::string, std::string> attributes;
  std::string section;  // FieldData, PointData, Points, Cells
  std::string bytes;    // decoded payload (without the UInt64 header)
  template <class T>
  std::vector<T> as() const {
    std::vector<T> v(bytes.size() / sizeof(T));
    if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
    return v;
  }
};

struct Vtu {
  std::map<std::string, std::string> file_attributes, piece_attributes;
  std::vector<VtuArray> arrays;
  const VtuArray* find(const std::string& section, const std::string& name) const {
    for (const VtuArray& a : arrays)
      if (a.section == section && a.attributes.count("Name") && a.attributes.at("Name") == name) return &a;
    return nullptr;
  }
};

inline std::string base64_decode(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;  // padding, whitespace
    acc = (acc << 6) | std::uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += char((acc >> bits) & 0xff);
    }
  }
  return out;
}

// Parses name="value" pairs of a tag's text.
inline std::map<std::string, std::string> parse_attributes(const std::string& tag) {
  std::map<std::string, std::string> a;
  std::size_t i = tag.find_first_of(" \t\n");
  while (i != std::string::npos && i < tag.size()) {
    const std::size_t eq = tag.find('=', i);
    if (eq == std::string::npos) break;
    std::size_t k0 = tag.find_first_not_of(" \t\n", i);
    const std::string key = tag.substr(k0, eq - k0);
    const char q = tag[eq + 1];
    const std::size_t end = tag.find(q, eq + 2);
    if (end == std::string::npos) throw std::runtime_error("unterminated attribute in <" + tag + ">");
    a[key] = tag.substr(eq + 2, end - eq - 2);
    i = end + 1;
  }
  return a;
}

inline Vtu parse_vtu(const std::string& text) {
  Vtu v;
  const std::size_t appended = text.find("<AppendedData");
  const std::size_t head_end = appended == std::string::npos ? text.size() : appended;
  std::string section;
  std::vector<std::uint64_t> offsets;
  std::size_t i = 0;
  while ((i = text.find('<', i)) < head_end) {
    const std::size_t close = text.find('>', i);
    if (close == std::string::npos) throw std::runtime_error("unterminated tag");
    std::string tag = text.substr(i + 1, close - i - 1);
    const bool self_closing = !tag.empty() && tag.back() == '/';
    if (self_closing) tag.pop_back();
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n"));
    i = close + 1;
    if (name == "VTKFile") v.file_attributes = parse_attributes(tag);
    if (name == "Piece") v.piece_attributes = parse_attributes(tag);
    if (name == "FieldData" || name == "PointData" || name == "Points" || name == "Cells") section = name;
    if (name == "DataArray") {
      VtuArray a;
      a.attributes = parse_attributes(tag);
      a.section = section;
      if (a.attributes["format"] == "binary") {
        const std::size_t end = text.find("</DataArray>", i);
        const std::string raw = base64_decode(text.substr(i, end - i));
        std::uint64_t n = 0;
        std::memcpy(&n, raw.data(), 8);
        if (raw.size() < 8 + n) throw std::runtime_error("short base64 array");
        a.bytes = raw.substr(8, n);
        i = end;
      }
      v.arrays.push_back(std::move(a));
    }
  }
  if (appended != std::string::npos) {
    const std::size_t base = text.find('_', appended) + 1;
    for (VtuArray& a : v.arrays) {
      if (a.attributes["format"] != "appended") continue;
      const std::size_t at = base + std::stoull(a.attributes["offset"]);
      std::uint64_t n = 0;
      if (at + 8 > text.size()) throw std::runtime_error("appended offset past the end");
      std::memcpy(&n, text.data() + at, 8);
      if (at + 8 + n > text.size()) throw std::runtime_error("appended array past the end");
      a.bytes = text.substr(at + 8, n);
    }
    if (text.find("</AppendedData>", base) == std::string::npos) throw std::runtime_error("no </AppendedData>");
  }
  if (text.find("</VTKFile>") == std::string::npos) throw std::runtime_error("no </VTKFile>");
  return v;
}

}  // namespace sds_io_test
