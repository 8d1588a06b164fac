// validate(): every invariant of spec §6, reported as one line per violation.
#include "complex/complex.h"

#include <algorithm>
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

  // The link of every cell is a single cycle or a single path (2D). 3D (sphere/disk) is pending.
  if (dim_ == 2) validate_links_2d(out);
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

}  // namespace sds
