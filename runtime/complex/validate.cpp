// validate(): every invariant of spec §6, reported as one line per violation.
#include "complex/complex.h"

#include <algorithm>
#include <cstdint>
#include <sstream>

namespace sds {
namespace {

std::string cell_name(const Complex& k, CellIndex c) {
  std::ostringstream o;
  o << "cell " << c;
  if (k.alive(c)) o << " (id " << k.id(c) << ")";
  return o.str();
}

std::string simplex_name(const Complex& k, SimplexIndex s) {
  std::ostringstream o;
  o << "simplex " << s << " (";
  for (int i = 0; i < k.simplex_size(); ++i) o << (i ? " " : "") << k.simplex(s)[i];
  o << ")";
  return o.str();
}

// A (dim-1)-face as sorted cells, with the orientation its simplex induces on it.
struct FacetUse {
  std::array<CellIndex, kMaxDim> face;
  SimplexIndex simplex;
  int sign;
};

}  // namespace

std::vector<std::string> Complex::validate() const {
  std::vector<std::string> out;
  const int n = simplex_size();

  // Pure: dim+1 distinct live cells per simplex; positive orientation.
  bool cells_ok = true;
  for (SimplexIndex s : simplices()) {
    const Simplex& t = simplex_[s];
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      if (!alive(t[i])) {
        out.push_back(simplex_name(*this, s) + " references dead or missing cell " + std::to_string(t[i]));
        ok = false;
      }
      for (int j = i + 1; j < n; ++j)
        if (t[i] == t[j]) {
          out.push_back(simplex_name(*this, s) + " repeats cell " + std::to_string(t[i]) + " (not dim+1 distinct cells)");
          ok = false;
        }
    }
    cells_ok &= ok;
    if (!ok) continue;
    double v = signed_volume(s);
    if (!(v > 0)) {
      std::ostringstream o;
      o << simplex_name(*this, s) << " is not positively oriented (signed " << (dim_ == 2 ? "area " : "volume ") << v << ")";
      out.push_back(o.str());
    }
  }
  if (!cells_ok) return out;  // the remaining checks assume simplices name live cells

  // Every (dim-1)-face in 1 or 2 simplices, and two simplices sharing it induce opposite
  // orientations on it (a consistently oriented manifold).
  std::vector<FacetUse> facets;
  facets.reserve(simplex_count_ * n);
  for (SimplexIndex s : simplices()) {
    const Simplex& t = simplex_[s];
    for (int skip = 0; skip < n; ++skip) {
      FacetUse u{{kNone, kNone, kNone}, s, (skip % 2) ? -1 : 1};
      int m = 0;
      for (int i = 0; i < n; ++i)
        if (i != skip) u.face[m++] = t[i];
      for (int i = 0; i < m; ++i)  // sort and track the permutation's parity
        for (int j = 0; j + 1 < m - i; ++j)
          if (u.face[j] > u.face[j + 1]) std::swap(u.face[j], u.face[j + 1]), u.sign = -u.sign;
      facets.push_back(u);
    }
  }
  std::sort(facets.begin(), facets.end(), [](const FacetUse& a, const FacetUse& b) {
    return a.face != b.face ? a.face < b.face : a.simplex < b.simplex;
  });
  for (std::size_t i = 0, j; i < facets.size(); i = j) {
    for (j = i + 1; j < facets.size() && facets[j].face == facets[i].face; ++j) {
    }
    std::ostringstream name;
    name << (dim_ == 2 ? "edge (" : "face (");
    for (int k = 0; k < dim_; ++k) name << (k ? " " : "") << facets[i].face[k];
    name << ")";
    if (j - i > 2) {
      out.push_back(name.str() + " belongs to " + std::to_string(j - i) + " simplices (at most 2 allowed)");
    } else if (j - i == 2 && facets[i].sign == facets[i + 1].sign) {
      out.push_back(name.str() + " is shared by " + simplex_name(*this, facets[i].simplex) + " and " +
                    simplex_name(*this, facets[i + 1].simplex) + " with the same orientation (inconsistent orientation)");
    }
  }

  // Adjacency (incidence) matches the simplices, and is symmetric.
  for (CellIndex c = 0; c < alive_.size(); ++c) {
    if (!alive_[c]) continue;
    const auto& inc = incidence_[c];
    for (std::size_t i = 0; i < inc.size(); ++i) {
      SimplexIndex s = inc[i];
      if (!simplex_alive(s) || std::find(simplex_[s].begin(), simplex_[s].begin() + n, c) == simplex_[s].begin() + n)
        out.push_back(cell_name(*this, c) + " lists simplex " + std::to_string(s) + " that does not contain it");
      if (std::find(inc.begin() + i + 1, inc.end(), s) != inc.end())
        out.push_back(cell_name(*this, c) + " lists simplex " + std::to_string(s) + " twice");
    }
  }
  for (SimplexIndex s : simplices())
    for (int i = 0; i < n; ++i) {
      const auto& inc = incidence_[simplex_[s][i]];
      if (std::find(inc.begin(), inc.end(), s) == inc.end())
        out.push_back(cell_name(*this, simplex_[s][i]) + " is in " + simplex_name(*this, s) +
                      " but its incidence does not list it");
    }
  for (CellIndex c = 0; c < alive_.size(); ++c) {
    if (!alive_[c]) continue;
    for (CellIndex d : neighbours(c)) {
      if (alive(d) && !adjacent(d, c))
        out.push_back("adjacency is not symmetric: " + cell_name(*this, c) + " has neighbour " + std::to_string(d) +
                      " but not the reverse");
    }
  }

  // No dangling cell unless the organism is a single cell.
  if (cell_count_ > 1)
    for (CellIndex c = 0; c < alive_.size(); ++c)
      if (alive_[c] && incidence_[c].empty()) out.push_back(cell_name(*this, c) + " is dangling (in no simplex)");

  // The link of every cell is a single cycle or a single path (2D), a triangulated sphere or
  // disk (3D).
  if (dim_ == 2) {
    validate_links_2d(out);
  } else {
    for (CellIndex c = 0; c < alive_.size(); ++c)
      if (alive_[c] && !incidence_[c].empty()) validate_link(c, out);
  }
  return out;
}

void Complex::validate_links_2d(std::vector<std::string>& out) const {
  std::vector<CellIndex> ring;
  bool closed;
  for (CellIndex c = 0; c < alive_.size(); ++c) {
    if (!alive_[c] || incidence_[c].empty()) continue;
    if (!link_2d(c, ring, closed))
      out.push_back("the link of " + cell_name(*this, c) + " is not a single cycle or a single path");
  }
}

// --- 3D links ---

void Complex::link_3d(CellIndex c, std::vector<std::array<CellIndex, 3>>& tris) const {
  tris.clear();
  if (!alive(c)) return;
  for (SimplexIndex s : incidence_[c]) {
    const Simplex& t = simplex_[s];
    // The face opposite c, oriented as the boundary of the tetrahedron (outward from c): for
    // c at position i, an even permutation of t that brings c to the front.
    if (t[0] == c) tris.push_back({t[1], t[2], t[3]});
    else if (t[1] == c) tris.push_back({t[0], t[3], t[2]});
    else if (t[2] == c) tris.push_back({t[3], t[0], t[1]});
    else if (t[3] == c) tris.push_back({t[2], t[1], t[0]});
  }
}

namespace {

// Open-addressing tables for classify_surface: directed edges -> triangle, and vertex ids.
struct SurfaceScratch {
  std::vector<std::uint64_t> edge_key;  // (a << 32 | b) + 1; 0 = empty
  std::vector<std::uint32_t> edge_tri;
  std::vector<std::uint32_t> vertex;  // id + 1; 0 = empty
  std::vector<std::uint32_t> parent;
  std::size_t mask = 0;
};

inline std::size_t slot_hash(std::uint64_t key, std::size_t mask) {
  return std::size_t((key * 0x9e3779b97f4a7c15ull) >> 40) & mask;
}

}  // namespace

Complex::LinkShape classify_surface(const std::array<CellIndex, 3>* tris, std::size_t n) {
  using Shape = Complex::LinkShape;
  if (n == 0) return Shape::Invalid;
  thread_local SurfaceScratch w;
  std::size_t size = 16;
  while (size < 6 * n) size *= 2;  // load factor <= 1/2 for the 3n directed edges
  w.mask = size - 1;
  w.edge_key.assign(size, 0);
  w.edge_tri.resize(size);
  w.vertex.assign(size, 0);
  w.parent.resize(n);
  std::size_t V = 0;
  // Each directed edge once: a repeat means an edge in 3+ triangles or two triangles using an
  // edge the same way (inconsistent orientation).
  for (std::uint32_t i = 0; i < n; ++i) {
    w.parent[i] = i;
    for (int j = 0; j < 3; ++j) {
      const CellIndex a = tris[i][j], b = tris[i][(j + 1) % 3];
      if (a == b) return Shape::Invalid;
      const std::uint64_t key = (std::uint64_t(a) << 32 | b) + 1;
      std::size_t h = slot_hash(key, w.mask);
      while (w.edge_key[h] != 0 && w.edge_key[h] != key) h = (h + 1) & w.mask;
      if (w.edge_key[h] == key) return Shape::Invalid;
      w.edge_key[h] = key;
      w.edge_tri[h] = i;
      const std::uint32_t vkey = a + 1;
      std::size_t g = slot_hash(vkey, w.mask);
      while (w.vertex[g] != 0 && w.vertex[g] != vkey) g = (g + 1) & w.mask;
      if (w.vertex[g] == 0) w.vertex[g] = vkey, ++V;
    }
  }
  auto find = [&](std::uint32_t x) {
    while (w.parent[x] != x) x = w.parent[x] = w.parent[w.parent[x]];
    return x;
  };
  std::size_t B = 0, components = n;
  for (std::uint32_t i = 0; i < n; ++i)
    for (int j = 0; j < 3; ++j) {
      const CellIndex a = tris[i][j], b = tris[i][(j + 1) % 3];
      const std::uint64_t reverse = (std::uint64_t(b) << 32 | a) + 1;
      std::size_t h = slot_hash(reverse, w.mask);
      while (w.edge_key[h] != 0 && w.edge_key[h] != reverse) h = (h + 1) & w.mask;
      if (w.edge_key[h] == 0) {
        ++B;  // a boundary edge of the surface
        continue;
      }
      std::uint32_t x = find(i), y = find(w.edge_tri[h]);
      if (x != y) w.parent[x] = y, --components;
    }
  if (components != 1) return Shape::Invalid;
  const std::size_t E = (3 * n + B) / 2;  // interior edges are used twice, boundary edges once
  const long chi = long(V) - long(E) + long(n);
  if (B == 0 && chi == 2) return Shape::Sphere;
  if (B > 0 && chi == 1) return Shape::Disk;
  return Shape::Invalid;
}

Complex::LinkShape Complex::link_shape_3d(CellIndex c) const {
  thread_local std::vector<std::array<CellIndex, 3>> tris;
  link_3d(c, tris);
  return classify_surface(tris.data(), tris.size());
}

void Complex::validate_link(CellIndex c, std::vector<std::string>& out) const {
  if (dim_ == 2) {
    std::vector<CellIndex> ring;
    bool closed;
    if (!link_2d(c, ring, closed))
      out.push_back("the link of " + cell_name(*this, c) + " is not a single cycle or a single path");
    return;
  }
  if (link_shape_3d(c) == LinkShape::Invalid) {
    std::ostringstream o;
    o << "the link of " << cell_name(*this, c) << " (" << incidence_[c].size()
      << " tetrahedra) is not a triangulated sphere or disk";
    out.push_back(o.str());
  }
}

// --- local validation ---
// A facet in three or more simplices, or two simplices inducing the same orientation on a
// facet, makes the link of each of its cells invalid, so checking the links of every cell of
// the stars covers the facet checks of validate() there.

std::vector<std::string> Complex::validate_star(const CellIndex* cells, std::size_t n) const {
  std::vector<std::string> out;
  const int m = simplex_size();
  std::vector<SimplexIndex> star;
  std::vector<CellIndex> touched;
  for (std::size_t i = 0; i < n; ++i) {
    CellIndex c = cells[i];
    if (!alive(c)) continue;
    touched.push_back(c);
    if (incidence_[c].empty() && cell_count_ > 1) out.push_back(cell_name(*this, c) + " is dangling (in no simplex)");
    for (SimplexIndex s : incidence_[c]) star.push_back(s);
  }
  std::sort(star.begin(), star.end());
  star.erase(std::unique(star.begin(), star.end()), star.end());
  for (SimplexIndex s : star) {
    if (!simplex_alive(s)) {
      out.push_back("a cell lists dead simplex " + std::to_string(s));
      continue;
    }
    const Simplex& t = simplex_[s];
    bool ok = true;
    for (int i = 0; i < m; ++i) {
      if (!alive(t[i])) {
        out.push_back(simplex_name(*this, s) + " references dead or missing cell " + std::to_string(t[i]));
        ok = false;
        continue;
      }
      for (int j = i + 1; j < m; ++j)
        if (t[i] == t[j]) out.push_back(simplex_name(*this, s) + " repeats cell " + std::to_string(t[i])), ok = false;
      const auto& inc = incidence_[t[i]];
      if (std::find(inc.begin(), inc.end(), s) == inc.end())
        out.push_back(cell_name(*this, t[i]) + " is in " + simplex_name(*this, s) + " but its incidence does not list it");
      touched.push_back(t[i]);
    }
    if (!ok) continue;
    if (!(signed_volume(s) > 0)) {
      std::ostringstream o;
      o << simplex_name(*this, s) << " is not positively oriented (signed volume " << signed_volume(s) << ")";
      out.push_back(o.str());
    }
  }
  if (!out.empty()) return out;
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  for (CellIndex c : touched) {
    for (SimplexIndex s : incidence_[c])
      if (!simplex_alive(s) || std::find(simplex_[s].begin(), simplex_[s].begin() + m, c) == simplex_[s].begin() + m)
        out.push_back(cell_name(*this, c) + " lists simplex " + std::to_string(s) + " that does not contain it");
    if (!incidence_[c].empty()) validate_link(c, out);
  }
  return out;
}

}  // namespace sds
