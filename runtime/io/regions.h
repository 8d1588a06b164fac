// Cell regions for 2D pictures: each cell's share of the organism, approximating its Voronoi
// region clipped to the organism (the seed's Figure 34).
#pragma once

#include "io/frame.h"

#include <cstdint>
#include <vector>

namespace sds::io {

struct Point2 {
  double x, y;
};

// The region of a cell is the polygon through the centres of its triangles in order around it
// (the circumcentre for a non-obtuse triangle, the centroid for an obtuse or degenerate one, so
// every centre lies in its triangle). A boundary cell's open fan is closed by the midpoints of
// its two boundary edges and the cell itself. Neighbouring regions share their borders exactly,
// so the regions tile the organism. A cell in no triangle gets a 16-gon of its radius.
// A cell where several fans meet (a non-manifold vertex) gets one polygon per fan.
struct CellRegions {
  std::vector<Point2> points;
  std::vector<std::uint32_t> start;  // polygon p is points[start[p] .. start[p+1]); size polygons+1
  std::vector<std::int32_t> cell;    // the cell of each polygon; a cell's polygons are consecutive

  std::size_t polygon_count() const { return cell.size(); }
};

// The frame must be valid (validate()) and 2D; z is ignored. Triangles may come in either
// orientation.
CellRegions cell_regions_2d(const Frame& frame);

Point2 triangle_centre(Point2 a, Point2 b, Point2 c);

}  // namespace sds::io
