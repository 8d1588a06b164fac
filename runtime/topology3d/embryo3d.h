// Initial 3D embryos: a closed triangulated surface (a sphere, ellipsoid or box built here, or
// a user's OBJ file) filled with well-shaped tetrahedra by TetGen at about the requested count.
#pragma once

#include "complex/complex.h"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sds::mesh3d {

// A closed, consistently outward-oriented triangulated surface.
struct Surface {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 3>> triangles;
};

// Fills a closed surface with tetrahedra: TetGen (constrained Delaunay refined to a radius-edge
// ratio of 1.6, all its mesh optimisations), its long surface edges first subdivided to about
// the mesh spacing, the volume bound adjusted over a few runs until the cell count is within a
// few percent of `cells` where TetGen's refinement allows (a fixed surface's own vertices are a
// lower bound; TetGen may split the surface, which makes surface cells smaller than interior
// ones). Then flips (topo3d::improve_quality), smoothing and peeling of boundary slivers
// raise the smallest dihedral angles (about 9 degrees at worst on an OBJ surface).
// Tetrahedra are positively oriented; each cell's radius is half the mean length of its edges,
// so edges sit near the rest length r_a + r_b. Throws std::runtime_error if TetGen rejects the
// surface (self-intersecting, not closed).
Complex tetrahedralise(const Surface& s, int cells);

// Surfaces of the built-in shapes centred at the origin, with edges of about `spacing`.
Surface sphere_surface(double rx, double ry, double rz, double spacing);
Surface box_surface(double width, double height, double depth, double spacing);

// The embryos of the genome's shapes (dimensions in world units, about `cells` cells: the surface
// spacing is chosen, then the volume bound, to land near the count). Their surface is kept as
// built (TetGen adds points inside only), so surface and interior cells are alike in size;
// smallest dihedral angle about 15 degrees. Throw
// std::invalid_argument on non-positive sizes or counts.
Complex sphere(double radius, int cells);
Complex ellipsoid(double rx, double ry, double rz, int cells);
Complex box(double width, double height, double depth, int cells);

// How the cells of a 3D complex divide between its surface (cells on a boundary face) and its
// interior, with their mean radii and the smallest radius: the measure of an even embryo.
struct CellSizes {
  int surface = 0, interior = 0;
  double surface_radius = 0, interior_radius = 0;  // means (0 for an empty part)
  double smallest_radius = 0;
};
CellSizes cell_sizes(const Complex& k);

// Reads a closed triangulated OBJ surface ('v x y z' and 'f a b c ...' lines, polygons fanned
// into triangles, 'i/t/n' and negative indices accepted, other lines ignored). On bad input
// returns nullopt with "file:line: what is wrong" in *error: unreadable file, malformed
// numbers, indices out of range, degenerate faces, an edge not on exactly two faces (not
// closed), inconsistent orientation. An inward-facing surface is turned outward.
std::optional<Surface> read_obj(const std::string& path, std::string* error);
// read_obj then tetrahedralise; TetGen's failures are reported in *error too.
std::optional<Complex> mesh(const std::string& path, int cells, std::string* error);

}  // namespace sds::mesh3d
