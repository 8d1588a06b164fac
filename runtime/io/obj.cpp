#include "io/obj.h"

#include "io/atomic_file.h"
#include "io/text.h"

#include <charconv>

namespace sds::io {

namespace {

void put(std::string& out, double v) {  // float precision is what a viewer keeps
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, static_cast<float>(v));
  out.append(b, r.ptr);
}

Result write_obj_unchecked(const SurfaceFrame& f, const std::filesystem::path& path) {
  const bool normals = !f.nx.empty();
  const std::vector<Rgb> colours = vertex_colours(f);
  std::string out = "# SDS organism surface, step " + std::to_string(f.step) + ", time " + number(f.time) + "\n";
  if (!f.scalar.empty()) out += "# vertex colours: " + colour_legend(f) + "\n";
  out += "# " + std::to_string(f.vertex_count()) + " vertices, " + std::to_string(f.triangles.size()) + " faces\n";
  out.reserve(out.size() + f.vertex_count() * (normals ? 110 : 60) + f.triangles.size() * 40);
  for (std::size_t v = 0; v < f.vertex_count(); ++v) {
    out += "v ";
    put(out, f.x[v]), out += ' ', put(out, f.y[v]), out += ' ', put(out, f.z[v]);
    out += ' ', put(out, colours[v].r), out += ' ', put(out, colours[v].g), out += ' ', put(out, colours[v].b);
    out += '\n';
  }
  if (normals)
    for (std::size_t v = 0; v < f.vertex_count(); ++v) {
      out += "vn ";
      put(out, f.nx[v]), out += ' ', put(out, f.ny[v]), out += ' ', put(out, f.nz[v]);
      out += '\n';
    }
  for (const auto& t : f.triangles) {
    out += 'f';
    for (std::int32_t v : t) {
      char b[16];
      const auto r = std::to_chars(b, b + sizeof b, v + 1);
      out += ' ';
      out.append(b, r.ptr);
      if (normals) out += "//", out.append(b, r.ptr);
    }
    out += '\n';
  }
  return write_file_atomically(path, out);
}

}  // namespace

Result write_obj(const SurfaceFrame& frame, const std::filesystem::path& path) {
  if (Result r = validate(frame); !r) return Result::failure("cannot write '" + path.string() + "': " + r.message());
  try {
    return write_obj_unchecked(frame, path);
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path.string() + "': " + e.what());
  }
}

}  // namespace sds::io
