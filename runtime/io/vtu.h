// VTK XML UnstructuredGrid (.vtu) frames, for ParaView: cells as points (Float64 x,y,z), simplices
// as VTK_TRIANGLE (5) / VTK_TETRA (10) cells, every per-cell array as point data.
#pragma once

#include "io/frame.h"

#include <filesystem>

namespace sds::io {

enum class VtuEncoding {
  // Default. One <AppendedData encoding="raw"> block: each array is a UInt64 byte count then the
  // little-endian bytes, written straight from memory (fastest, smallest; what VTK itself writes).
  // The file is not well-formed XML past <AppendedData>, so generic XML parsers cannot read it.
  appended_raw,
  // Each DataArray holds base64 of (UInt64 byte count + bytes): about 4/3 the size and slower,
  // but the whole file is well-formed XML (python's xml.etree can read it).
  inline_base64,
};

struct VtuOptions {
  VtuEncoding encoding = VtuEncoding::appended_raw;
};

// Writes the frame atomically. Field data holds TimeValue (Float64) and Step (Int64); point data
// holds "radius" (if given), each Frame::point_data array as Float64 and each int_point_data
// array as Int32, in the frame's order. Simplices are written as given (the caller keeps them
// positively oriented).
Result write_vtu(const Frame& frame, const std::filesystem::path& path, const VtuOptions& options = {});

}  // namespace sds::io
