// Property test (issue 5): 10^5 random 3D operations — divisions in random directions (internal
// and on the boundary), divisions without a direction, deaths, moves, flips, edge removals,
// pushes repaired as after physics, and quality passes — on random embryos, with
// validate_star() after every operation, validate() every 1000 operations and at the end of
// each embryo's run.
#include "helpers.h"

#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <array>
#include <cstdint>

using namespace sds;
using namespace sds::test3d;

namespace {

struct Rng {
  std::uint64_t s;
  std::uint64_t next() {  // splitmix64
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) / double(1ull << 53); }
  std::size_t below(std::size_t n) { return std::size_t(uniform() * double(n)); }
  Eigen::Vector3d direction() {
    Eigen::Vector3d d;
    do d = Eigen::Vector3d(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
    while (d.squaredNorm() < 1e-4 || d.squaredNorm() > 0.25);
    return d.normalized();
  }
};

enum Op { kDivide, kDivideFree, kKill, kMove, kFlip, kEdgeRemoval, kPush, kOps };
const char* kOpNames[kOps] = {"divide", "divide (least resistance)", "kill", "move", "flip", "edge removal",
                              "push and repair"};

struct Tally {
  long tried[kOps] = {}, done[kOps] = {}, boundary_divisions = 0, internal_divisions = 0, boundary_tried = 0;
};

CellIndex random_cell(const Complex& k, Rng& rng) {
  for (;;) {
    CellIndex c = CellIndex(rng.below(k.cell_slots()));
    if (k.alive(c)) return c;
  }
}

void check_local(const Complex& k, const std::vector<CellIndex>& touched, long op, const char* what) {
  auto v = k.validate_star(touched.data(), touched.size());
  if (!v.empty()) {
    INFO("operation " << op << " (" << what << ") broke the complex:\n" << joined(v));
    REQUIRE(v.empty());
  }
}

Complex run(Complex k, std::uint64_t seed, long ops, Tally& t) {
  Rng rng{seed};
  std::vector<CellIndex> touched;
  for (long i = 0; i < ops; ++i) {
    double r = rng.uniform();
    Op op = r < 0.40 ? kDivide : r < 0.45 ? kDivideFree : r < 0.70 ? kKill : r < 0.78 ? kMove : r < 0.88 ? kFlip
          : r < 0.94 ? kEdgeRemoval : kPush;
    if (k.cell_count() > 1500 && (op == kDivide || op == kDivideFree)) op = kKill;
    if (k.cell_count() < 120 && op == kKill) op = kDivide;
    CellIndex c = random_cell(k, rng);
    touched.clear();
    ++t.tried[op];
    bool ok = false;
    switch (op) {
      case kDivide:
      case kDivideFree: {
        bool boundary = topo3d::on_boundary(k, c);
        t.boundary_tried += boundary;
        topo3d::Division d = op == kDivide ? topo3d::divide(k, c, rng.direction()) : topo3d::divide(k, c);
        ok = d.ok;
        if (ok) {
          touched = {d.fore, d.aft};
          (boundary ? t.boundary_divisions : t.internal_divisions)++;
        }
        break;
      }
      case kKill:
        touched = k.neighbours(c);
        ok = topo3d::kill(k, c);
        break;
      case kMove:
        ok = topo3d::move(k, c, rng.direction(), 0.3 * k.radius(c)) > 0;
        touched = {c};
        break;
      case kFlip: {
        SimplexIndex s = k.incident(c)[rng.below(k.incident(c).size())];
        const Simplex tet = k.simplex(s);
        touched.assign(tet.begin(), tet.end());
        std::size_t kind = rng.below(3), a = rng.below(4), b = (a + 1 + rng.below(3)) % 4;
        if (kind == 0) {
          CellIndex f[3];
          int m = 0;
          for (std::size_t j = 0; j < 4; ++j)
            if (j != a) f[m++] = tet[j];
          ok = topo3d::flip23(k, f[0], f[1], f[2]);
        } else if (kind == 1) {
          ok = topo3d::flip32(k, tet[a], tet[b]);
        } else {
          CellIndex x = kNone;
          for (std::size_t j = 0; j < 4; ++j)
            if (j != a && j != b) x = tet[j];
          ok = topo3d::flip44(k, tet[a], tet[b], x);
        }
        break;
      }
      case kEdgeRemoval: {
        // A random edge of a random tetrahedron of c; on the boundary, whatever the bend half the time.
        const Simplex tet = k.simplex(k.incident(c)[rng.below(k.incident(c).size())]);
        const std::size_t a = rng.below(4), b = (a + 1 + rng.below(3)) % 4;
        std::vector<CellIndex> ring;
        std::vector<SimplexIndex> tets;
        bool closed;
        topo3d::edge_ring(k, tet[a], tet[b], ring, tets, closed);
        touched = ring;
        touched.push_back(tet[a]);
        touched.push_back(tet[b]);
        topo3d::Flip f;
        ok = topo3d::plan_edge_removal(k, tet[a], tet[b], f, rng.uniform() < 0.5 ? 180.0 : topo3d::kMaxBoundaryFlipDeg);
        if (ok) topo3d::apply(k, f);
        break;
      }
      case kPush: {
        // What the mesh stage meets after physics: a cell displaced (up to 1.2 radii) so that
        // tetrahedra of its star turn over, repaired by flips and surface repairs, else put back
        // as it was and smoothed.
        const Complex before = k;
        const Eigen::Vector3d p0 = k.pos3(c);
        k.pos3(c) = p0 + (0.3 + 0.9 * rng.uniform()) * k.radius(c) * rng.direction();
        bool inverted = false;
        for (SimplexIndex s : k.incident(c)) inverted |= !(k.signed_volume(s) > 0);
        if (!inverted) {
          k.pos3(c) = p0;
          break;
        }
        ok = topo3d::repair_inverted(k) == 0;
        if (!ok) {
          k = before;
          topo3d::smooth_cell(k, c, true);
        }
        // The repairs change only the stars of the pushed cell's neighbourhood.
        for (CellIndex x : before.neighbours(c))
          if (k.alive(x)) {
            touched.push_back(x);
            for (CellIndex y : k.neighbours(x)) touched.push_back(y);
          }
        touched.push_back(c);
        std::sort(touched.begin(), touched.end());
        touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
        for (CellIndex x : touched)
          for (SimplexIndex s : k.incident(x)) REQUIRE(k.signed_volume(s) > 0);
        break;
      }
      case kOps: break;
    }
    if (ok) ++t.done[op];
    check_local(k, touched, i, kOpNames[op]);
    // There is no physics here to relax the tissue after divisions, so a smoothing pass and a
    // quality pass stand in for it now and then (both are checked by the full validate()).
    if ((i + 1) % 500 == 0) topo3d::smooth(k, 1);
    if ((i + 1) % 2000 == 0) topo3d::improve_quality(k, {18.0, 24, 1});
    if ((i + 1) % 1000 == 0) REQUIRE_VALID(k);
  }
  REQUIRE_VALID(k);
  return k;
}

}  // namespace

TEST_CASE("10^5 random 3D operations keep every invariant", "[runtime3d][property]") {
  Tally t;
  const long per_embryo = 25000;
  run(mesh3d::sphere(1.5, 400), 1, per_embryo, t);
  run(mesh3d::box(2.0, 1.5, 1.0, 400), 2, per_embryo, t);
  run(mesh3d::ellipsoid(2.0, 1.0, 0.8, 400), 3, per_embryo, t);
  run(mesh3d::sphere(1.0, 150), 4, per_embryo, t);
  long total = 0;
  for (int op = 0; op < kOps; ++op) {
    total += t.tried[op];
    WARN(kOpNames[op] << ": " << t.done[op] << " of " << t.tried[op]);
  }
  WARN("divisions: " << t.internal_divisions << " internal, " << t.boundary_divisions << " of " << t.boundary_tried
                      << " on the boundary");
  CHECK(total >= 100000);
  // The operations really happen (a test of no-ops would prove nothing).
  CHECK(t.done[kDivide] > 0.85 * t.tried[kDivide]);
  CHECK(t.done[kDivideFree] > 0.85 * t.tried[kDivideFree]);
  CHECK(t.done[kKill] > 0.75 * t.tried[kKill]);
  CHECK(t.done[kMove] > 0.5 * t.tried[kMove]);
  CHECK(t.done[kFlip] > 0.05 * t.tried[kFlip]);
  CHECK(t.done[kEdgeRemoval] > 0.02 * t.tried[kEdgeRemoval]);
  CHECK(t.done[kPush] > 0.1 * t.tried[kPush]);
  CHECK(t.boundary_divisions > 1000);
}

TEST_CASE("random 3D operations are deterministic for a seed", "[runtime3d][property]") {
  Tally t1, t2;
  const Complex embryo = mesh3d::sphere(1.0, 200);
  Complex a = run(embryo, 7, 3000, t1), b = run(embryo, 7, 3000, t2);
  REQUIRE(a.cell_slots() == b.cell_slots());
  REQUIRE(a.simplex_slots() == b.simplex_slots());
  for (CellIndex c = 0; c < a.cell_slots(); ++c) {
    REQUIRE(a.alive(c) == b.alive(c));
    if (!a.alive(c)) continue;
    REQUIRE(a.id(c) == b.id(c));
    for (int d = 0; d < 3; ++d) REQUIRE(a.position_data(c)[d] == b.position_data(c)[d]);
  }
  for (SimplexIndex s = 0; s < a.simplex_slots(); ++s) REQUIRE(a.simplex(s) == b.simplex(s));
  CHECK(t1.done[kDivide] > 0);
  CHECK(t1.done[kKill] > 0);
}
