#include "io/pvd.h"

#include "io/atomic_file.h"
#include "io/text.h"

namespace sds::io {

std::string pvd_text(const std::vector<PvdEntry>& entries) {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (const PvdEntry& e : entries) {
    out += "    <DataSet timestep=\"";
    append_number(out, e.time);
    out += "\" group=\"\" part=\"0\" file=\"" + xml_escape(e.file) + "\"/>\n";
  }
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

Result PvdSeries::add(double time, const std::string& file) {
  try {
    bool found = false;
    for (PvdEntry& e : entries_)
      if (e.file == file) {
        e.time = time;
        found = true;
      }
    if (!found) entries_.push_back(PvdEntry{time, file});
    return rewrite();
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path_.string() + "': " + e.what());
  }
}

Result PvdSeries::rewrite() const {
  try {
    return write_file_atomically(path_, pvd_text(entries_));
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path_.string() + "': " + e.what());
  }
}

}  // namespace sds::io
