#include "io/vtu.h"

#include "io/atomic_file.h"
#include "io/text.h"

#include <bit>
#include <cstring>

namespace sds::io {

static_assert(std::endian::native == std::endian::little, "the VTU writer declares LittleEndian");

namespace {

// One DataArray: its XML attributes (without format/offset) and the bytes it holds.
struct Block {
  std::string attributes;
  const void* data;
  std::uint64_t bytes;
};

std::string array_attributes(const char* type, const std::string& name, int components = 1) {
  std::string a = std::string("type=\"") + type + "\"";
  if (!name.empty()) a += " Name=\"" + xml_escape(name) + "\"";
  if (components > 1) a += " NumberOfComponents=\"" + std::to_string(components) + "\"";
  return a;
}

// Appends the DataArray element of `b`: an empty element pointing into the appended data, or
// one holding its base64 text.
void append_array(std::string& xml, const Block& b, const char* indent, VtuEncoding encoding,
                  std::uint64_t& offset) {
  xml += indent;
  xml += "<DataArray " + b.attributes;
  if (encoding == VtuEncoding::appended_raw) {
    xml += " format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
    offset += sizeof(std::uint64_t) + b.bytes;
    return;
  }
  xml += " format=\"binary\">";
  std::string raw(sizeof(std::uint64_t) + b.bytes, '\0');
  std::memcpy(raw.data(), &b.bytes, sizeof b.bytes);
  if (b.bytes) std::memcpy(raw.data() + sizeof b.bytes, b.data, b.bytes);
  append_base64(xml, raw.data(), raw.size());
  xml += "</DataArray>\n";
}

struct Arrays {
  std::vector<double> points;
  std::vector<std::int32_t> connectivity;
  std::vector<std::int64_t> offsets;
  std::vector<std::uint8_t> types;
  std::int64_t step;
  double time;
};

void fill_arrays(const Frame& f, Arrays& a) {
  const std::size_t n = f.cell_count();
  a.points.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    a.points[3 * i] = f.x[i];
    a.points[3 * i + 1] = f.y[i];
    a.points[3 * i + 2] = f.z.empty() ? 0.0 : f.z[i];
  }
  const int k = f.dimensions + 1;
  a.connectivity.resize(f.simplices.size() * k);
  a.offsets.resize(f.simplices.size());
  a.types.assign(f.simplices.size(), f.dimensions == 2 ? 5 : 10);  // VTK_TRIANGLE, VTK_TETRA
  for (std::size_t s = 0; s < f.simplices.size(); ++s) {
    for (int j = 0; j < k; ++j) a.connectivity[s * k + j] = f.simplices[s][j];
    a.offsets[s] = std::int64_t(s + 1) * k;
  }
  a.step = f.step;
  a.time = f.time;
}

template <class T>
Block block(std::string attributes, const std::vector<T>& v) {
  return Block{std::move(attributes), v.data(), v.size() * sizeof(T)};
}

Result write_vtu_unchecked(const Frame& f, const std::filesystem::path& path, const VtuOptions& options) {
  Arrays a;
  fill_arrays(f, a);
  std::vector<Block> field{
      Block{"type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\"", &a.time, sizeof a.time},
      Block{"type=\"Int64\" Name=\"Step\" NumberOfTuples=\"1\"", &a.step, sizeof a.step}};
  std::vector<Block> point_data;
  if (!f.radius.empty()) point_data.push_back(block(array_attributes("Float64", "radius"), f.radius));
  for (const NamedArray& p : f.point_data) point_data.push_back(block(array_attributes("Float64", p.name), p.values));
  for (const NamedIntArray& p : f.int_point_data)
    point_data.push_back(block(array_attributes("Int32", p.name), p.values));
  const Block points = block(array_attributes("Float64", "Points", 3), a.points);
  const std::vector<Block> cells{block(array_attributes("Int32", "connectivity"), a.connectivity),
                                 block(array_attributes("Int64", "offsets"), a.offsets),
                                 block(array_attributes("UInt8", "types"), a.types)};

  const VtuEncoding enc = options.encoding;
  std::uint64_t offset = 0;
  std::string xml;
  xml += "<?xml version=\"1.0\"?>\n";
  xml += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  xml += "  <UnstructuredGrid>\n    <FieldData>\n";
  for (const Block& b : field) append_array(xml, b, "      ", enc, offset);
  xml += "    </FieldData>\n";
  xml += "    <Piece NumberOfPoints=\"" + std::to_string(f.cell_count()) + "\" NumberOfCells=\"" +
         std::to_string(f.simplices.size()) + "\">\n";
  xml += "      <PointData";
  if (!f.radius.empty()) xml += " Scalars=\"radius\"";
  xml += ">\n";
  for (const Block& b : point_data) append_array(xml, b, "        ", enc, offset);
  xml += "      </PointData>\n      <Points>\n";
  append_array(xml, points, "        ", enc, offset);
  xml += "      </Points>\n      <Cells>\n";
  for (const Block& b : cells) append_array(xml, b, "        ", enc, offset);
  xml += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n";

  AtomicFile file;
  if (Result r = file.open(path); !r) return r;
  if (enc == VtuEncoding::appended_raw) {
    xml += "  <AppendedData encoding=\"raw\">\n   _";
    (void)file.write(xml);
    auto raw = [&](const Block& b) {
      (void)file.write(&b.bytes, sizeof b.bytes);
      if (b.bytes) (void)file.write(b.data, b.bytes);
    };
    for (const Block& b : field) raw(b);
    for (const Block& b : point_data) raw(b);
    raw(points);
    for (const Block& b : cells) raw(b);
    (void)file.write("\n  </AppendedData>\n</VTKFile>\n");
  } else {
    xml += "</VTKFile>\n";
    (void)file.write(xml);
  }
  return file.commit();  // reports the first write error, if any
}

}  // namespace

Result write_vtu(const Frame& frame, const std::filesystem::path& path, const VtuOptions& options) {
  if (Result r = validate(frame); !r) return Result::failure("cannot write '" + path.string() + "': " + r.message());
  try {
    return write_vtu_unchecked(frame, path, options);
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path.string() + "': " + e.what());
  }
}

}  // namespace sds::io
