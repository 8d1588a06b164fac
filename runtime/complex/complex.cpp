#include "complex/complex.h"

#include <Eigen/Dense>

#include <algorithm>
#include <stdexcept>

namespace sds {

Complex::Complex(int dim) : dim_(dim) {
  if (dim != 2 && dim != 3) throw std::invalid_argument("Complex: dim must be 2 or 3");
}

CellIndex Complex::add_cell(const double* position, double radius) {
  CellIndex c;
  if (!free_cells_.empty()) {
    c = free_cells_.back();
    free_cells_.pop_back();
  } else {
    c = CellIndex(alive_.size());
    alive_.push_back(0);
    radius_.push_back(0);
    id_.push_back(0);
    incidence_.emplace_back();
    position_.resize(position_.size() + dim_);
  }
  alive_[c] = 1;
  radius_[c] = radius;
  id_[c] = next_id_++;
  incidence_[c].clear();
  std::copy(position, position + dim_, position_data(c));
  ++cell_count_;
  return c;
}

void Complex::remove_cell(CellIndex c) {
  if (!alive(c)) return;
  alive_[c] = 0;
  incidence_[c].clear();
  free_cells_.push_back(c);
  --cell_count_;
}

std::vector<CellIndex> Complex::cells() const {
  std::vector<CellIndex> out;
  out.reserve(cell_count_);
  for (CellIndex c = 0; c < alive_.size(); ++c)
    if (alive_[c]) out.push_back(c);
  return out;
}

SimplexIndex Complex::store_simplex(const Simplex& s) {
  SimplexIndex i;
  if (!free_simplices_.empty()) {
    i = free_simplices_.back();
    free_simplices_.pop_back();
  } else {
    i = SimplexIndex(simplex_.size());
    simplex_.emplace_back();
  }
  Simplex t;
  t.fill(kNone);
  for (int k = 0; k < simplex_size(); ++k) t[k] = s[k];
  simplex_[i] = t;
  ++simplex_count_;
  return i;
}

SimplexIndex Complex::add_simplex(const Simplex& s) {
  const SimplexIndex i = store_simplex(s);
  const Simplex& t = simplex_[i];
  for (int k = 0; k < simplex_size(); ++k) {
    CellIndex c = t[k];
    if (c < incidence_.size()) {
      auto& inc = incidence_[c];
      if (std::find(inc.begin(), inc.end(), i) == inc.end()) inc.push_back(i);
    }
  }
  return i;
}

void Complex::remove_simplex(SimplexIndex s) {
  if (!simplex_alive(s)) return;
  for (int k = 0; k < simplex_size(); ++k) {
    CellIndex c = simplex_[s][k];
    if (c >= incidence_.size()) continue;
    auto& inc = incidence_[c];
    auto it = std::find(inc.begin(), inc.end(), s);
    if (it != inc.end()) inc.erase(it);  // keep order: incidence order stays deterministic
  }
  simplex_[s].fill(kNone);
  free_simplices_.push_back(s);
  --simplex_count_;
}

void Complex::replace_simplices(const SimplexIndex* removed, std::size_t nr, const Simplex* added, std::size_t na,
                                SimplexIndex* slots_out) {
  // Removal: the cells of the removed simplices lose them (one order-keeping pass per cell
  // instead of a search per simplex), the slots go to the free list in order.
  touched_.clear();
  gone_.clear();
  for (std::size_t i = 0; i < nr; ++i) {
    const SimplexIndex s = removed[i];
    if (!simplex_alive(s)) continue;  // as remove_simplex: a dead (or repeated) slot is skipped
    for (int k = 0; k < simplex_size(); ++k) {
      const CellIndex c = simplex_[s][k];  // each touched cell once (a star has a few dozen)
      if (c < incidence_.size() && std::find(touched_.begin(), touched_.end(), c) == touched_.end())
        touched_.push_back(c);
    }
    simplex_[s].fill(kNone);
    free_simplices_.push_back(s);
    gone_.push_back(s);
    --simplex_count_;
  }
  for (CellIndex c : touched_) {
    auto& inc = incidence_[c];
    inc.erase(std::remove_if(inc.begin(), inc.end(),
                             [&](SimplexIndex s) { return std::find(gone_.begin(), gone_.end(), s) != gone_.end(); }),
              inc.end());
  }
  // Addition: a new slot is in no incidence list (dead slots never are), so only a cell repeated
  // within the simplex itself can be a duplicate.
  for (std::size_t i = 0; i < na; ++i) {
    const SimplexIndex s = store_simplex(added[i]);
    const Simplex& t = simplex_[s];
    for (int k = 0; k < simplex_size(); ++k) {
      const CellIndex c = t[k];
      bool repeated = false;
      for (int j = 0; j < k; ++j) repeated |= t[j] == c;
      if (c < incidence_.size() && !repeated) incidence_[c].push_back(s);
    }
    if (slots_out) slots_out[i] = s;
  }
}

std::vector<SimplexIndex> Complex::simplices() const {
  std::vector<SimplexIndex> out;
  out.reserve(simplex_count_);
  for (SimplexIndex s = 0; s < simplex_.size(); ++s)
    if (simplex_alive(s)) out.push_back(s);
  return out;
}

std::vector<CellIndex> Complex::neighbours(CellIndex c) const {
  std::vector<CellIndex> out;
  for (SimplexIndex s : incidence_[c])
    for (int k = 0; k < simplex_size(); ++k)
      if (simplex_[s][k] != c) out.push_back(simplex_[s][k]);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::size_t Complex::valence(CellIndex c) const { return neighbours(c).size(); }

bool Complex::adjacent(CellIndex a, CellIndex b) const {
  for (SimplexIndex s : incidence_[a])
    for (int k = 0; k < simplex_size(); ++k)
      if (simplex_[s][k] == b) return true;
  return false;
}

double Complex::signed_volume(const Simplex& s) const {
  if (dim_ == 2) {
    Eigen::Vector2d a = pos2(s[0]), b = pos2(s[1]), c = pos2(s[2]);
    Eigen::Vector2d u = b - a, v = c - a;
    return 0.5 * (u.x() * v.y() - u.y() * v.x());
  }
  Eigen::Map<const Eigen::Vector3d> a(position_data(s[0])), b(position_data(s[1])), c(position_data(s[2])),
      d(position_data(s[3]));
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

double Complex::signed_volume(SimplexIndex s) const { return signed_volume(simplex_[s]); }

std::vector<SimplexIndex> Complex::simplices_containing(const CellIndex* face, int n) const {
  std::vector<SimplexIndex> out;
  if (n <= 0) return out;
  for (SimplexIndex s : incidence_[face[0]]) {
    bool all = true;
    for (int i = 1; i < n && all; ++i)
      all = std::find(simplex_[s].begin(), simplex_[s].begin() + simplex_size(), face[i]) !=
            simplex_[s].begin() + simplex_size();
    if (all) out.push_back(s);
  }
  return out;
}

bool Complex::link_2d(CellIndex c, std::vector<CellIndex>& ring, bool& closed) const {
  ring.clear();
  closed = false;
  // Each incident triangle, rotated so c comes first, contributes the directed link edge x -> y.
  // Small links (every sane one) live on the stack: this runs once per division and per query.
  const std::size_t n = incidence_[c].size();
  constexpr std::size_t kSmall = 32;
  std::array<std::pair<CellIndex, CellIndex>, kSmall> small;
  std::vector<std::pair<CellIndex, CellIndex>> big;
  std::pair<CellIndex, CellIndex>* edges = small.data();
  if (n > kSmall) {
    big.resize(n);
    edges = big.data();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Simplex& t = simplex_[incidence_[c][i]];
    int k = t[0] == c ? 0 : t[1] == c ? 1 : t[2] == c ? 2 : -1;
    if (k < 0) return false;
    edges[i] = {t[(k + 1) % 3], t[(k + 2) % 3]};
  }
  if (n == 0) return false;
  auto successor = [&](CellIndex x, int& count) {
    CellIndex y = kNone;
    count = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (edges[i].first == x) y = edges[i].second, ++count;
    return y;
  };
  // Start at a vertex that is no edge's head (a path's first vertex), else anywhere (a cycle).
  CellIndex start = edges[0].first;
  for (std::size_t i = 0; i < n; ++i) {
    bool has_pred = false;
    for (std::size_t j = 0; j < n; ++j) has_pred |= edges[j].second == edges[i].first;
    if (!has_pred) {
      start = edges[i].first;
      break;
    }
  }
  ring.push_back(start);
  CellIndex x = start;
  for (std::size_t steps = 0; steps < n; ++steps) {
    int count;
    CellIndex y = successor(x, count);
    if (count != 1) return false;
    if (y == start) {
      closed = true;
      return steps + 1 == n;
    }
    if (std::find(ring.begin(), ring.end(), y) != ring.end()) return false;
    ring.push_back(y);
    x = y;
  }
  return ring.size() == n + 1;  // a path of n edges using every edge
}

bool Complex::on_boundary(CellIndex c) const {
  thread_local std::vector<CellIndex> ring;  // reused: no allocation once warm
  bool closed;
  return link_2d(c, ring, closed) && !closed;
}

}  // namespace sds
