// Quality 2D embryos: an outline filled with well-shaped triangles at about a requested
// number of cells, radii set so that every edge sits near its rest length (r_a + r_b = |e|).
//
// Method: the boundary is resampled at spacing h by arc length (corners, i.e. turns of more
// than 25 degrees, are kept exactly); the inside is filled with a hexagonal lattice of spacing h
// (centred on the origin), dropping lattice points closer than 0.55 h to the boundary; the
// points and the boundary (as constraints) go into CGAL's constrained Delaunay triangulation,
// CGAL's Delaunay mesher (Ruppert/Shewchuk refinement, angle bound 20.7 degrees) fixes the few
// bad triangles of the band between the boundary and the lattice, and a few sweeps of
// Laplacian smoothing of that band, followed by Delaunay flips, make it near-equilateral.
// h is chosen from the area A and perimeter P so that 2A/(sqrt(3) h^2) + P/(2h) + 1 = cells
// (the vertex count of a regular triangulation of that region), then corrected once from the
// actual count.
#pragma once

#include "complex/complex.h"
#include "mesh/outline.h"

#include <cstdint>
#include <string>

namespace sds::mesh {

struct FillReport {
  double spacing = 0;          // the lattice spacing h used
  std::int64_t requested = 0;  // cells asked for
  std::int64_t steiner = 0;    // points the refinement added
};

// Fills a normalized outline (see outline.h) with about `cells` cells (at least 3).
// Throws std::invalid_argument for an empty outline or cells < 1.
Complex fill(const Outline& outline, std::int64_t cells, FillReport* report = nullptr);

// The spec's 2D shapes, centred on the origin.
Complex disk(double radius, std::int64_t cells, FillReport* report = nullptr);
Complex ellipse(double rx, double ry, std::int64_t cells, FillReport* report = nullptr);
Complex rect(double width, double height, std::int64_t cells, FillReport* report = nullptr);

// Sets every radius so that r_a + r_b is as close as possible to |e| over the cell's edges
// (least squares, Gauss-Seidel from half the mean incident edge length).
void set_rest_radii(Complex& k);

// Quality measures of a 2D complex.
struct Quality {
  double min_angle = 0, max_angle = 0;  // degrees, over all triangles
  double mean_min_angle = 0;            // mean over triangles of each triangle's smallest angle
  std::size_t max_valence_interior = 0, min_valence_interior = 0;
  std::size_t max_valence_boundary = 0, min_valence_boundary = 0;
  double max_rest_error = 0;   // max over edges of | |e| - (r_a + r_b) | / |e|
  double mean_rest_error = 0;  // mean of the same
  double p95_rest_error = 0;   // its 95th percentile
};
Quality measure(const Complex& k);

}  // namespace sds::mesh
