// The ParaView series file (series.pvd): a VTK Collection with one DataSet (timestep, file) per
// frame written so far, rewritten atomically after each frame so it always lists whole frames.
#pragma once

#include "io/result.h"

#include <filesystem>
#include <string>
#include <vector>

namespace sds::io {

struct PvdEntry {
  double time;
  std::string file;  // relative to the .pvd's directory, with '/' separators
};

// The collection's text, entries in the order given.
std::string pvd_text(const std::vector<PvdEntry>& entries);

class PvdSeries {
 public:
  explicit PvdSeries(std::filesystem::path path) : path_(std::move(path)) {}

  // Adds (or, for a file already listed, updates) an entry and rewrites the file. Call it after
  // the frame's file is complete. If the rewrite fails the entry is kept, so the next
  // successful rewrite lists it.
  Result add(double time, const std::string& file);
  Result rewrite() const;

  const std::filesystem::path& path() const { return path_; }
  const std::vector<PvdEntry>& entries() const { return entries_; }

 private:
  std::filesystem::path path_;
  std::vector<PvdEntry> entries_;
};

}  // namespace sds::io
