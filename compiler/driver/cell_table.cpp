#include "driver/cell_table.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace sds {

SdsCells CellTable::view() {
  protein_ptr_.clear();
  state_ptr_.clear();
  gene_ptr_.clear();
  for (auto& p : protein) protein_ptr_.push_back(p.data());
  for (auto& s : state) state_ptr_.push_back(s.data());
  for (auto& g : gene_prev) gene_ptr_.push_back(g.data());
  SdsCells c{};
  c.x = x.data();
  c.y = y.data();
  c.z = z.data();
  c.radius = radius.data();
  c.mass = mass.data();
  c.volume = volume.data();
  c.age = age.data();
  c.generation = generation.data();
  c.tissue = tissue.data();
  c.on_boundary = on_boundary.data();
  c.id = id.data();
  c.protein = protein_ptr_.data();
  c.state = state_ptr_.data();
  c.gene_prev = gene_ptr_.data();
  c.nbr_begin = nbr_begin.data();
  c.nbr_index = nbr_index.data();
  return c;
}

OutputTable::OutputTable(const ir::Kernel& k, int64_t n) {
  size_t N = static_cast<size_t>(n);
  gene_activity.assign(static_cast<size_t>(k.genes), std::vector<double>(N));
  protein_rate.assign(static_cast<size_t>(k.proteins), std::vector<double>(N));
  field.assign(static_cast<size_t>(k.fields), std::vector<double>(N));
  state_value.assign(static_cast<size_t>(k.states), std::vector<double>(N));
  protein_value.assign(static_cast<size_t>(k.proteins), std::vector<double>(N));
  state_set.assign(static_cast<size_t>(k.states), std::vector<uint8_t>(N));
  protein_set.assign(static_cast<size_t>(k.proteins), std::vector<uint8_t>(N));
  for (auto* v : {&growth, &move_x, &move_y, &move_z, &divide_x, &divide_y, &divide_z}) v->assign(N, 0);
  die.assign(N, 0);
  divide.assign(N, 0);
  become.assign(N, 0);
}

SdsOutputs OutputTable::view() {
  auto ptrs = [](auto& vv, auto& out) {
    out.clear();
    for (auto& v : vv) out.push_back(v.data());
    return out.data();
  };
  SdsOutputs o{};
  o.gene_activity = ptrs(gene_activity, ga_);
  o.protein_rate = ptrs(protein_rate, pr_);
  o.field = ptrs(field, fi_);
  o.state_value = ptrs(state_value, sv_);
  o.protein_value = ptrs(protein_value, pv_);
  o.state_set = ptrs(state_set, ss_);
  o.protein_set = ptrs(protein_set, ps_);
  o.growth = growth.data();
  o.move_x = move_x.data();
  o.move_y = move_y.data();
  o.move_z = move_z.data();
  o.die = die.data();
  o.divide = divide.data();
  o.divide_x = divide_x.data();
  o.divide_y = divide_y.data();
  o.divide_z = divide_z.data();
  o.become = become.data();
  return o;
}

std::vector<double> OutputTable::values(int64_t i) const {
  size_t c = static_cast<size_t>(i);
  std::vector<double> v;
  for (const auto* vv : {&gene_activity, &protein_rate, &field, &state_value, &protein_value})
    for (const auto& a : *vv) v.push_back(a[c]);
  for (const auto* vv : {&state_set, &protein_set})
    for (const auto& a : *vv) v.push_back(a[c]);
  for (const auto* a : {&growth, &move_x, &move_y, &move_z, &divide_x, &divide_y, &divide_z}) v.push_back((*a)[c]);
  v.push_back(die[c]);
  v.push_back(divide[c]);
  v.push_back(become[c]);
  return v;
}

CellTable synthetic_cells(const ir::Kernel& k, int64_t n, uint64_t seed) {
  CellTable t;
  t.n = n;
  size_t N = static_cast<size_t>(n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  bool three = k.dimensions == 3;
  int64_t side = three ? std::max<int64_t>(1, static_cast<int64_t>(std::ceil(std::cbrt(static_cast<double>(n)))))
                       : std::max<int64_t>(1, static_cast<int64_t>(std::ceil(std::sqrt(static_cast<double>(n)))));
  t.x.resize(N);
  t.y.resize(N);
  t.z.assign(N, 0);
  auto coords = [&](int64_t i, int64_t& a, int64_t& b, int64_t& c) {
    a = i % side;
    b = three ? (i / side) % side : i / side;
    c = three ? i / (side * side) : 0;
  };
  for (int64_t i = 0; i < n; ++i) {
    int64_t a, b, c;
    coords(i, a, b, c);
    size_t s = static_cast<size_t>(i);
    // A triangular lattice in 2D (odd rows shifted), cubic in 3D; jittered.
    t.x[s] = static_cast<double>(a) + (three ? 0.0 : 0.5 * static_cast<double>(b % 2)) + 0.1 * (u(rng) - 0.5) -
             static_cast<double>(side) / 2;
    t.y[s] = static_cast<double>(b) * (three ? 1.0 : 0.866) + 0.1 * (u(rng) - 0.5) - static_cast<double>(side) / 2;
    if (three) t.z[s] = static_cast<double>(c) + 0.1 * (u(rng) - 0.5) - static_cast<double>(side) / 2;
  }
  t.nbr_begin.reserve(N + 1);
  t.nbr_begin.push_back(0);
  t.on_boundary.resize(N);
  for (int64_t i = 0; i < n; ++i) {
    int64_t a, b, c;
    coords(i, a, b, c);
    std::vector<std::array<int64_t, 3>> offs;
    if (three) {
      offs = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
              {1, 1, 0}, {-1, -1, 0}, {0, 1, 1}, {0, -1, -1}, {1, 0, 1}, {-1, 0, -1}};
    } else {
      int64_t sh = b % 2;  // neighbours of a shifted row
      offs = {{1, 0, 0}, {-1, 0, 0}, {sh - 1, 1, 0}, {sh, 1, 0}, {sh - 1, -1, 0}, {sh, -1, 0}};
    }
    int count = 0;
    for (const auto& o : offs) {
      int64_t aa = a + o[0], bb = b + o[1], cc = c + o[2];
      if (aa < 0 || bb < 0 || cc < 0 || aa >= side || bb >= side || (three && cc >= side)) continue;
      int64_t j = three ? aa + side * (bb + side * cc) : aa + side * bb;
      if (j >= n) continue;
      t.nbr_index.push_back(static_cast<int32_t>(j));
      ++count;
    }
    t.on_boundary[static_cast<size_t>(i)] = count < static_cast<int>(offs.size()) ? 1 : 0;
    t.nbr_begin.push_back(static_cast<int32_t>(t.nbr_index.size()));
  }
  t.radius.resize(N);
  t.mass.resize(N);
  t.volume.resize(N);
  t.age.resize(N);
  t.generation.resize(N);
  t.tissue.resize(N);
  t.id.resize(N);
  for (size_t i = 0; i < N; ++i) {
    t.radius[i] = 0.5 + u(rng);
    t.volume[i] = three ? 4.18879 * std::pow(t.radius[i], 3) : 3.14159 * t.radius[i] * t.radius[i];
    t.mass[i] = t.volume[i];
    t.age[i] = 10 * u(rng);
    t.generation[i] = static_cast<int32_t>(8 * u(rng));
    t.tissue[i] = k.tissues > 0 ? static_cast<int32_t>(rng() % static_cast<uint64_t>(k.tissues)) : 0;
    t.id[i] = rng();
  }
  auto column = [&](auto gen) {
    std::vector<double> c(N);
    for (auto& v : c) v = gen();
    return c;
  };
  for (int32_t p = 0; p < k.proteins; ++p) t.protein.push_back(column([&] { return u(rng); }));
  for (int32_t s = 0; s < k.states; ++s) t.state.push_back(column([&] { return 4 * u(rng) - 2; }));
  for (int32_t g = 0; g < k.genes; ++g)
    t.gene_prev.push_back(column([&] { double r = u(rng); return r < 0.4 ? 0.0 : r < 0.8 ? 1.0 : u(rng); }));
  for (int32_t p = 0; p < k.params; ++p) t.params.push_back(u(rng));
  return t;
}

}  // namespace sds
