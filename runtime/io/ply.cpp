#include "io/ply.h"

#include "io/atomic_file.h"
#include "io/text.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>

namespace sds::io {

static_assert(std::endian::native == std::endian::little, "the PLY writer declares binary_little_endian");

namespace {

std::uint8_t byte(double c) { return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255)); }

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  out.append(b, sizeof b);
}

void put_text(std::string& out, float v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  out.append(b, r.ptr);
}

std::string header(const SurfaceFrame& f, bool binary, bool normals, bool scalar) {
  std::string h = "ply\nformat ";
  h += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  h += "comment SDS organism surface, step " + std::to_string(f.step) + ", time " + number(f.time) + "\n";
  if (scalar) h += "comment colour: " + colour_legend(f) + ", also as quality\n";
  h += "element vertex " + std::to_string(f.vertex_count()) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (scalar) h += "property float quality\n";
  h += "element face " + std::to_string(f.triangles.size()) + "\n";
  h += "property list uchar int vertex_indices\nend_header\n";
  return h;
}

Result write_ply_unchecked(const SurfaceFrame& f, const std::filesystem::path& path, const PlyOptions& o) {
  const bool normals = !f.nx.empty(), scalar = !f.scalar.empty();
  const std::vector<Rgb> colours = vertex_colours(f);
  std::string out = header(f, o.binary, normals, scalar);
  const std::size_t n = f.vertex_count();
  if (o.binary) {
    out.reserve(out.size() + n * (12 + (normals ? 12 : 0) + 3 + (scalar ? 4 : 0)) + 13 * f.triangles.size());
    for (std::size_t v = 0; v < n; ++v) {
      put(out, float(f.x[v])), put(out, float(f.y[v])), put(out, float(f.z[v]));
      if (normals) put(out, float(f.nx[v])), put(out, float(f.ny[v])), put(out, float(f.nz[v]));
      put(out, byte(colours[v].r)), put(out, byte(colours[v].g)), put(out, byte(colours[v].b));
      if (scalar) put(out, float(f.scalar[v]));
    }
    for (const auto& t : f.triangles) put(out, std::uint8_t(3)), put(out, t[0]), put(out, t[1]), put(out, t[2]);
  } else {
    for (std::size_t v = 0; v < n; ++v) {
      float values[7] = {float(f.x[v]), float(f.y[v]), float(f.z[v])};
      int count = 3;
      if (normals) values[count++] = float(f.nx[v]), values[count++] = float(f.ny[v]), values[count++] = float(f.nz[v]);
      for (int i = 0; i < count; ++i) put_text(out, values[i]), out += ' ';
      for (double c : {colours[v].r, colours[v].g, colours[v].b}) {
        char b[8];
        const auto r = std::to_chars(b, b + sizeof b, int(byte(c)));
        out.append(b, r.ptr), out += ' ';
      }
      out.pop_back();
      if (scalar) out += ' ', put_text(out, float(f.scalar[v]));
      out += '\n';
    }
    for (const auto& t : f.triangles) {
      out += '3';
      for (std::int32_t v : t) {
        char b[16];
        const auto r = std::to_chars(b, b + sizeof b, v);
        out += ' ', out.append(b, r.ptr);
      }
      out += '\n';
    }
  }
  return write_file_atomically(path, out);
}

}  // namespace

Result write_ply(const SurfaceFrame& frame, const std::filesystem::path& path, const PlyOptions& options) {
  if (Result r = validate(frame); !r) return Result::failure("cannot write '" + path.string() + "': " + r.message());
  try {
    return write_ply_unchecked(frame, path, options);
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path.string() + "': " + e.what());
  }
}

}  // namespace sds::io
