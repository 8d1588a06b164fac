// The 3D invariants of spec §6: validate() accepts valid tetrahedral complexes and reports each
// kind of violation; validate_star() sees the same problems locally; classify_surface().
#include "helpers.h"

#include <algorithm>

using namespace sds;
using namespace sds::test3d;
using Shape = Complex::LinkShape;

namespace sds::test3d {
std::vector<std::array<CellIndex, 3>> boundary_faces(const Complex& k) {
  std::vector<std::array<CellIndex, 3>> out;
  for (SimplexIndex s : k.simplices()) {
    const Simplex& t = k.simplex(s);
    // Faces opposite each vertex, oriented outward (boundary orientation of the tetrahedron).
    const std::array<CellIndex, 3> faces[4] = {
        {t[1], t[2], t[3]}, {t[0], t[3], t[2]}, {t[0], t[1], t[3]}, {t[0], t[2], t[1]}};
    for (const auto& f : faces)
      if (k.simplices_containing(f.data(), 3).size() == 1) out.push_back(f);
  }
  return out;
}
}  // namespace sds::test3d

namespace {

bool mentions(const std::vector<std::string>& v, const std::string& what) {
  return std::any_of(v.begin(), v.end(), [&](const std::string& s) { return s.find(what) != std::string::npos; });
}

}  // namespace

TEST_CASE("classify_surface: sphere, disk and the shapes that are neither", "[runtime3d][validate]") {
  using T = std::array<CellIndex, 3>;
  std::vector<T> tetra = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  CHECK(classify_surface(tetra.data(), tetra.size()) == Shape::Sphere);
  std::vector<T> one = {{0, 1, 2}};
  CHECK(classify_surface(one.data(), one.size()) == Shape::Disk);
  std::vector<T> three = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}};  // a tetrahedron minus a face
  CHECK(classify_surface(three.data(), three.size()) == Shape::Disk);
  std::vector<T> bowtie = {{0, 1, 2}, {0, 3, 4}};  // two triangles sharing only a vertex
  CHECK(classify_surface(bowtie.data(), bowtie.size()) == Shape::Invalid);
  std::vector<T> flipped = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 2, 1}};  // one face turned over
  CHECK(classify_surface(flipped.data(), flipped.size()) == Shape::Invalid);
  // An annulus (a square ring of 8 triangles): connected, manifold, Euler characteristic 0.
  std::vector<T> annulus;
  for (CellIndex i = 0; i < 4; ++i) {
    CellIndex a = i, b = (i + 1) % 4, c = 4 + i, d = 4 + (i + 1) % 4;
    annulus.push_back({a, b, d});
    annulus.push_back({a, d, c});
  }
  CHECK(classify_surface(annulus.data(), annulus.size()) == Shape::Invalid);
  // Two tetrahedron surfaces glued at a vertex (pinched): edge-disconnected.
  std::vector<T> pinched = tetra;
  for (T t : tetra) {
    for (CellIndex& x : t) x = x == 0 ? 0 : x + 10;
    pinched.push_back(t);
  }
  CHECK(classify_surface(pinched.data(), pinched.size()) == Shape::Invalid);
  std::vector<T> fin = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};  // an edge on three triangles
  CHECK(classify_surface(fin.data(), fin.size()) == Shape::Invalid);
}

TEST_CASE("valid tetrahedral complexes pass, with sphere and disk links", "[runtime3d][validate]") {
  Complex one(3);
  for (int i = 0; i < 4; ++i) add(one, i == 1, i == 2, i == 3);
  add_tet(one, 0, 1, 2, 3);
  REQUIRE_VALID(one);
  for (CellIndex c : one.cells()) CHECK(one.link_shape_3d(c) == Shape::Disk);

  Complex bp = bipyramid();
  REQUIRE_VALID(bp);

  Complex oct = octahedron_star();
  REQUIRE_VALID(oct);
  CHECK(oct.link_shape_3d(0) == Shape::Sphere);
  for (CellIndex c = 1; c <= 6; ++c) CHECK(oct.link_shape_3d(c) == Shape::Disk);
  std::vector<CellIndex> all = oct.cells();
  CHECK(oct.validate_star(all.data(), all.size()).empty());
}

TEST_CASE("validate reports each broken 3D invariant", "[runtime3d][validate]") {
  SECTION("negative volume") {
    Complex k = bipyramid();
    Simplex s = k.simplex(0);
    k.remove_simplex(0);
    std::swap(s[0], s[1]);
    k.add_simplex(s);
    CHECK(mentions(k.validate(), "not positively oriented"));
  }
  SECTION("a repeated cell") {
    Complex k = bipyramid();
    k.add_simplex({0, 1, 1, 3});
    CHECK(mentions(k.validate(), "repeats cell"));
  }
  SECTION("a face in three tetrahedra") {
    Complex k = bipyramid();
    CellIndex e = add(k, 0.2, 0.1, 2.0);
    add_tet(k, 0, 1, 2, e);
    auto v = k.validate();
    CHECK(mentions(v, "belongs to 3 simplices"));
    CHECK(mentions(v, "is not a triangulated sphere or disk"));
  }
  SECTION("two tetrahedra sharing only a vertex: the link is pinched") {
    Complex k(3);
    add(k, 0, 0, 0);
    add(k, 1, 0, 0), add(k, 0, 1, 0), add(k, 0, 0, 1);
    add(k, -1, 0, 0), add(k, 0, -1, 0), add(k, 0, 0, -1);
    add_tet(k, 0, 1, 2, 3);
    add_tet(k, 0, 4, 5, 6);
    auto v = k.validate();
    REQUIRE(v.size() == 1);
    CHECK(mentions(v, "the link of cell 0"));
    CellIndex c0 = 0;
    CHECK(mentions(k.validate_star(&c0, 1), "the link of cell 0"));
  }
  SECTION("two tetrahedra sharing only an edge") {
    Complex k(3);
    add(k, 0, 0, 0), add(k, 0, 0, 1);
    add(k, 1, 0, 0.5), add(k, 1, 1, 0.5), add(k, -1, 0, 0.5), add(k, -1, -1, 0.5);
    add_tet(k, 0, 1, 2, 3);
    add_tet(k, 0, 1, 4, 5);
    auto v = k.validate();
    CHECK(mentions(v, "the link of cell 0"));
    CHECK(mentions(v, "the link of cell 1"));
  }
  SECTION("incidence out of step, and a dangling cell") {
    Complex k = octahedron_star();
    k.incidence_for_testing(0).pop_back();
    CHECK(mentions(k.validate(), "its incidence does not list it"));
    Complex d = octahedron_star();
    add(d, 5, 5, 5);
    CHECK(mentions(d.validate(), "is dangling"));
  }
}

TEST_CASE("validate_star checks only the given stars", "[runtime3d][validate]") {
  Complex k = octahedron_star();
  // Invert one far tetrahedron by moving its apex through the base: it is in the star of 5.
  k.pos3(5) = Eigen::Vector3d(0, 0, -0.5);
  CellIndex c1 = 1, c5 = 5;
  CHECK(mentions(k.validate_star(&c5, 1), "not positively oriented"));
  CHECK(mentions(k.validate_star(&c1, 1), "not positively oriented"));  // 1 shares tetrahedra with 5
  CHECK(!k.validate().empty());
}
