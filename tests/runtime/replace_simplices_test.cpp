// Complex::replace_simplices (the batch used by division) against the remove_simplex/add_simplex
// sequence it stands for: the same slots, simplices, incidence lists (in order) and free list.
#include "helpers.h"

#include "mesh/embryo.h"

#include <random>

using namespace sds;
using namespace sds::test;

namespace {

void require_same(const Complex& a, const Complex& b) {
  REQUIRE(a.simplex_slots() == b.simplex_slots());
  REQUIRE(a.simplex_count() == b.simplex_count());
  for (SimplexIndex s = 0; s < a.simplex_slots(); ++s) REQUIRE(a.simplex(s) == b.simplex(s));
  REQUIRE(a.cell_slots() == b.cell_slots());
  for (CellIndex c = 0; c < a.cell_slots(); ++c) REQUIRE(a.incident(c) == b.incident(c));
}

}  // namespace

TEST_CASE("replace_simplices equals removing then adding one by one", "[runtime][complex]") {
  Complex base = mesh::disk_embryo(8, 1.0, 0.2, 3);
  std::mt19937_64 rng(11);
  for (int round = 0; round < 200; ++round) {
    Complex one = base, batch = base;
    // A star (as in a division), sometimes with a repeated and a dead slot, replaced by random
    // new triangles on its cells, some of them appended past the free list.
    std::vector<CellIndex> cells = base.cells();
    CellIndex c = cells[rng() % cells.size()];
    std::vector<SimplexIndex> removed = base.incident(c);
    if (removed.empty()) continue;  // a cell the earlier rounds left without triangles
    std::shuffle(removed.begin(), removed.end(), rng);
    if (round % 3 == 0) removed.push_back(removed.front());  // repeated: skipped the second time
    std::vector<CellIndex> around = base.neighbours(c);
    around.push_back(c);
    std::vector<Simplex> added;
    const int na = int(removed.size()) + int(rng() % 4);
    for (int i = 0; i < na; ++i) {
      Simplex t{around[rng() % around.size()], around[rng() % around.size()], around[rng() % around.size()], kNone};
      added.push_back(t);  // possibly with a repeated cell: incidence gets it once
    }
    for (SimplexIndex s : removed) one.remove_simplex(s);
    std::vector<SimplexIndex> slots_one;
    for (const Simplex& t : added) slots_one.push_back(one.add_simplex(t));
    std::vector<SimplexIndex> slots_batch(added.size());
    batch.replace_simplices(removed.data(), removed.size(), added.data(), added.size(), slots_batch.data());
    REQUIRE(slots_one == slots_batch);
    require_same(one, batch);
    // The free lists agree too: the next slots handed out are the same.
    for (int i = 0; i < 3; ++i) REQUIRE(one.add_triangle(0, 1, 2) == batch.add_triangle(0, 1, 2));
    base = one;  // keep mutating (the complex need not stay valid: both are raw)
    if (round % 20 == 19) base = mesh::disk_embryo(8, 1.0, 0.2, std::uint64_t(round));
  }
}
