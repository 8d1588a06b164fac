#include "mesh/embryo.h"

#include "mesh/random.h"

#include <cmath>
#include <vector>

namespace sds::mesh {
namespace {

bool star_positive(const Complex& k, CellIndex c) {
  for (SimplexIndex s : k.incident(c)) {
    const Simplex& t = k.simplex(s);
    Eigen::Vector2d u = k.pos2(t[1]) - k.pos2(t[0]), v = k.pos2(t[2]) - k.pos2(t[0]);
    double l2 = std::max({u.squaredNorm(), v.squaredNorm(), (v - u).squaredNorm()});
    if (!(0.5 * (u.x() * v.y() - u.y() * v.x()) > 1e-6 * l2)) return false;
  }
  return true;
}

void jitter_cells(Complex& k, double amount, std::uint64_t seed) {
  if (amount <= 0) return;
  SplitMix64 rng(seed);
  for (CellIndex c : k.cells()) {
    Eigen::Vector2d old = k.pos2(c);
    k.pos2(c) = old + Eigen::Vector2d(rng.uniform(-amount, amount), rng.uniform(-amount, amount));
    if (!star_positive(k, c)) k.pos2(c) = old;
  }
}

}  // namespace

Complex rect_embryo(int nx, int ny, double spacing, double jitter, std::uint64_t seed) {
  Complex k(2);
  auto at = [&](int i, int j) { return CellIndex(j * (nx + 1) + i); };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) k.add_cell(Eigen::Vector2d(i * spacing, j * spacing), 0.5 * spacing);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      CellIndex a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if ((i + j) % 2 == 0) {
        k.add_triangle(a, b, c);
        k.add_triangle(a, c, d);
      } else {
        k.add_triangle(a, b, d);
        k.add_triangle(b, c, d);
      }
    }
  jitter_cells(k, jitter * spacing, seed);
  return k;
}

Complex disk_embryo(int rings, double spacing, double jitter, std::uint64_t seed) {
  Complex k(2);
  std::vector<std::vector<CellIndex>> ring(rings + 1);
  ring[0].push_back(k.add_cell(Eigen::Vector2d(0, 0), 0.5 * spacing));
  for (int r = 1; r <= rings; ++r)
    for (int i = 0; i < 6 * r; ++i) {
      double a = 2 * M_PI * i / (6 * r);
      ring[r].push_back(k.add_cell(Eigen::Vector2d(r * spacing * std::cos(a), r * spacing * std::sin(a)), 0.5 * spacing));
    }
  for (int r = 1; r <= rings; ++r) {
    const auto& in = ring[r - 1];
    const auto& out = ring[r];
    const int n_in = int(in.size()), n_out = int(out.size());
    if (n_in == 1) {
      for (int j = 0; j < n_out; ++j) k.add_triangle(in[0], out[j], out[(j + 1) % n_out]);
      continue;
    }
    // Zip the rings by angle: advance whichever ring's next cell comes first.
    int i = 0, j = 0;
    while (i < n_in || j < n_out) {
      double next_in = double(i + 1) / n_in, next_out = double(j + 1) / n_out;
      if (j == n_out || (i < n_in && next_in < next_out)) {
        k.add_triangle(in[i % n_in], out[j % n_out], in[(i + 1) % n_in]);
        ++i;
      } else {
        k.add_triangle(in[i % n_in], out[j % n_out], out[(j + 1) % n_out]);
        ++j;
      }
    }
  }
  jitter_cells(k, jitter * spacing, seed);
  return k;
}

int smooth(Complex& k, int iterations, double step) {
  int moved = 0;
  std::vector<CellIndex> ring;
  bool closed;
  for (int it = 0; it < iterations; ++it)
    for (CellIndex c : k.cells()) {
      if (!k.link_2d(c, ring, closed) || !closed) continue;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (CellIndex n : ring) mean += k.pos2(n);
      mean /= double(ring.size());
      Eigen::Vector2d old = k.pos2(c);
      k.pos2(c) = old + step * (mean - old);
      if (star_positive(k, c)) ++moved;
      else k.pos2(c) = old;
    }
  return moved;
}

}  // namespace sds::mesh
