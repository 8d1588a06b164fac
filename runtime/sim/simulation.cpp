#include "sim/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <thread>

#include "topology/topology2d.h"

namespace sds {

namespace {
using Clock = std::chrono::steady_clock;

template <class T>
void fit(std::vector<T>& v, size_t n) {
  v.assign(n, T{});
}
template <class T>
void fit(std::vector<std::vector<T>>& v, size_t k, size_t n) {
  v.resize(k);
  for (auto& a : v) a.assign(n, T{});
}
template <class T>
std::vector<T*> ptrs(std::vector<std::vector<T>>& v) {
  std::vector<T*> p;
  for (auto& a : v) p.push_back(a.data());
  return p;
}
template <class T>
std::vector<const T*> cptrs(const std::vector<std::vector<T>>& v) {
  std::vector<const T*> p;
  for (const auto& a : v) p.push_back(a.data());
  return p;
}
}  // namespace

Simulation::Simulation(GenomeSpec genome, Organism organism, int threads)
    : genome_(std::move(genome)), org_(std::move(organism)), threads_(std::max(1, threads)) {
  org_.resize(genome_.proteins.size(), genome_.states.size(), genome_.genes.size());
}

bool Simulation::fail(const char* stage, const std::string& msg, int64_t cell_slot) {
  error_.stage = stage;
  error_.step = step_;
  error_.message = msg;
  error_.has_cell = cell_slot >= 0;
  if (cell_slot >= 0) error_.cell = org_.complex.id(static_cast<CellIndex>(cell_slot));
  return false;
}

bool Simulation::step() {
  using Stage = bool (Simulation::*)();
  static constexpr Stage stages[StageTimes::kStages] = {
      &Simulation::stage_kernel, &Simulation::stage_proteins, &Simulation::stage_growth,
      &Simulation::stage_actions, &Simulation::stage_physics, &Simulation::stage_mesh};
  for (int s = 0; s < StageTimes::kStages; ++s) {
    auto t0 = Clock::now();
    bool ok = (this->*stages[s])();
    times_.seconds[static_cast<size_t>(s)] += std::chrono::duration<double>(Clock::now() - t0).count();
    if (!ok) return false;
  }
  ++step_;
  time_ += genome_.dt;
  return true;
}

std::vector<double> Simulation::cell_volumes() const {
  const Complex& k = org_.complex;
  std::vector<double> v(k.cell_slots(), 0.0);
  double share = 1.0 / k.simplex_size();
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
    if (!k.simplex_alive(s)) continue;
    double a = std::fabs(k.signed_volume(s)) * share;
    for (int j = 0; j < k.simplex_size(); ++j) v[k.simplex(s)[static_cast<size_t>(j)]] += a;
  }
  return v;
}

// --- 1. kernel: every cell runs the genome on the state at the start of the step ---
bool Simulation::stage_kernel() {
  Complex& k = org_.complex;
  org_.resize();
  size_t n = k.cell_slots();
  int dim = k.dim();
  fit(x_, n);
  fit(y_, n);
  fit(z_, n);
  fit(boundary_, n);
  fit(ids_, n);
  volume_ = cell_volumes();
  nbr_begin_.assign(n + 1, 0);
  nbr_index_.clear();
  std::vector<double> radius(n, 0.0);
  for (CellIndex c = 0; c < n; ++c) {
    if (k.alive(c)) {
      const double* p = k.position_data(c);
      x_[c] = p[0];
      y_[c] = p[1];
      z_[c] = dim == 3 ? p[2] : 0.0;
      radius[c] = k.radius(c);
      ids_[c] = k.id(c);
      boundary_[c] = dim == 2 ? k.on_boundary(c) : 0;
      for (CellIndex j : k.neighbours(c)) nbr_index_.push_back(static_cast<int32_t>(j));
    }
    nbr_begin_[c + 1] = static_cast<int32_t>(nbr_index_.size());
  }
  size_t P = genome_.proteins.size(), S = genome_.states.size(), G = genome_.genes.size(), F = genome_.fields.size();
  fit(gene_out_, G, n);
  fit(rate_, P, n);
  fit(field_, F, n);
  fit(state_val_, S, n);
  fit(protein_val_, P, n);
  fit(state_set_, S, n);
  fit(protein_set_, P, n);
  fit(growth_, n);
  for (int c = 0; c < 3; ++c) {
    fit(move_[c], n);
    fit(divdir_[c], n);
  }
  fit(die_, n);
  fit(divide_, n);
  fit(become_, n);

  auto prot = cptrs(org_.protein), st = cptrs(org_.state), gp = cptrs(org_.gene);
  SdsCells cells{};
  cells.x = x_.data();
  cells.y = y_.data();
  cells.z = z_.data();
  cells.radius = radius.data();
  cells.mass = org_.mass.data();
  cells.volume = volume_.data();
  cells.age = org_.age.data();
  cells.generation = org_.generation.data();
  cells.tissue = org_.tissue.data();
  cells.on_boundary = boundary_.data();
  cells.id = ids_.data();
  cells.protein = prot.data();
  cells.state = st.data();
  cells.gene_prev = gp.data();
  cells.nbr_begin = nbr_begin_.data();
  cells.nbr_index = nbr_index_.data();
  SdsGlobals globals{genome_.params.data(), time_, genome_.dt, genome_.seed, static_cast<uint64_t>(step_)};
  auto ga = ptrs(gene_out_), pr = ptrs(rate_), fi = ptrs(field_), sv = ptrs(state_val_), pv = ptrs(protein_val_);
  auto ss = ptrs(state_set_), ps = ptrs(protein_set_);
  SdsOutputs out{};
  out.gene_activity = ga.data();
  out.protein_rate = pr.data();
  out.field = fi.data();
  out.growth = growth_.data();
  out.move_x = move_[0].data();
  out.move_y = move_[1].data();
  out.move_z = move_[2].data();
  out.die = die_.data();
  out.divide = divide_.data();
  out.divide_x = divdir_[0].data();
  out.divide_y = divdir_[1].data();
  out.divide_z = divdir_[2].data();
  out.become = become_.data();
  out.state_value = sv.data();
  out.state_set = ss.data();
  out.protein_value = pv.data();
  out.protein_set = ps.data();

  int64_t total = static_cast<int64_t>(n);
  // Disjoint ranges of at least 64 cells per thread (results do not depend on the split).
  int workers = static_cast<int>(std::min<int64_t>(threads_, total / 64 + 1));
  if (workers == 1) {
    genome_.kernel(&cells, &globals, &out, 0, total);
  } else {
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) {
      int64_t b = total * w / workers, e = total * (w + 1) / workers;
      pool.emplace_back([&, b, e] { genome_.kernel(&cells, &globals, &out, b, e); });
    }
    for (auto& t : pool) t.join();
  }
  for (CellIndex c = 0; c < n; ++c) {
    if (!k.alive(c)) continue;
    for (size_t g = 0; g < G; ++g)
      if (!std::isfinite(gene_out_[g][c]))
        return fail("kernel", "gene '" + genome_.genes[g] + "' has a non-finite activity", c);
  }
  // This step's activities are what gene names read next step.
  for (size_t g = 0; g < G; ++g) org_.gene[g].swap(gene_out_[g]);
  return true;
}

// --- 2. proteins: production/consumption, then diffusion and decay ---
bool Simulation::stage_proteins() {
  Complex& k = org_.complex;
  double dt = genome_.dt;
  for (size_t p = 0; p < genome_.proteins.size(); ++p) {
    std::vector<double>& P = org_.protein[p];
    for (CellIndex c = 0; c < k.cell_slots(); ++c) {
      if (!k.alive(c)) continue;
      double r = rate_[p][c];
      if (!std::isfinite(r))
        return fail("proteins", "protein '" + genome_.proteins[p].name + "' has a non-finite rate", c);
      P[c] += dt * r;
    }
  }
  if (!diffuse()) return false;
  for (size_t p = 0; p < genome_.proteins.size(); ++p)
    for (double& v : org_.protein[p]) v = std::min(1.0, std::max(0.0, v));
  return true;
}

// --- 3. growth: dr/dt from active genes; mass follows volume ---
bool Simulation::stage_growth() {
  Complex& k = org_.complex;
  for (CellIndex c = 0; c < k.cell_slots(); ++c) {
    if (!k.alive(c)) continue;
    double g = growth_[c];
    if (!std::isfinite(g)) return fail("growth", "non-finite growth rate", c);
    double r = std::max(1e-3, k.radius(c) + genome_.dt * g);
    k.set_radius(c, r);
    org_.mass[c] = cell_mass(k.dim(), r);
    org_.age[c] += genome_.dt;
  }
  return true;
}

// --- 4. actions, in increasing cell id: die, divide, become, set ---
bool Simulation::stage_actions() {
  Complex& k = org_.complex;
  std::vector<CellIndex> order = k.cells();
  std::sort(order.begin(), order.end(), [&](CellIndex a, CellIndex b) { return k.id(a) < k.id(b); });
  for (CellIndex c : order) {
    if (!k.alive(c)) continue;
    if (die_[c]) {
      if (k.cell_count() <= 1) continue;  // the last cell stays: an organism of none is no run
      topo2d::kill(k, c);
      continue;
    }
    for (size_t s = 0; s < genome_.states.size(); ++s)
      if (state_set_[s][c]) org_.state[s][c] = state_val_[s][c];
    for (size_t p = 0; p < genome_.proteins.size(); ++p)
      if (protein_set_[p][c]) org_.protein[p][c] = std::min(1.0, std::max(0.0, protein_val_[p][c]));
    if (become_[c] >= 0 && static_cast<size_t>(become_[c]) < genome_.tissues.size()) org_.tissue[c] = become_[c];
    if (divide_[c]) {
      if (static_cast<int64_t>(k.cell_count()) + 1 > genome_.max_cells)
        return fail("actions", "division would exceed world.max_cells = " + std::to_string(genome_.max_cells), c);
      Eigen::Vector2d dir(divdir_[0][c], divdir_[1][c]);
      topo2d::Division d = dir.squaredNorm() > 0 && std::isfinite(dir.squaredNorm())
                               ? topo2d::divide(k, c, dir.normalized())
                               : topo2d::divide(k, c);
      if (d.ok) {
        org_.inherit(d.aft, d.fore);
        for (CellIndex daughter : {d.aft, d.fore}) {
          org_.generation[daughter] += 1;
          org_.age[daughter] = 0;
          org_.mass[daughter] = cell_mass(k.dim(), k.radius(daughter));
        }
      }
    }
  }
  org_.resize();
  return true;
}

void Simulation::compact() {
  const Complex& k = org_.complex;
  live_ = k.cells();
  compact_of_.assign(k.cell_slots(), -1);
  for (size_t i = 0; i < live_.size(); ++i) compact_of_[live_[i]] = static_cast<int32_t>(i);
  triangles_.clear();
  edges_.clear();
  for (SimplexIndex t : k.simplices()) {
    const Simplex& s = k.simplex(t);
    std::array<int32_t, 3> tri{compact_of_[s[0]], compact_of_[s[1]], compact_of_[s[2]]};
    triangles_.push_back(tri);
    for (int e = 0; e < 3; ++e) {
      int32_t a = tri[static_cast<size_t>(e)], b = tri[static_cast<size_t>((e + 1) % 3)];
      edges_.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(edges_.begin(), edges_.end());
  // An edge in exactly one triangle is on the boundary.
  boundary_edges_.clear();
  for (size_t i = 0; i < edges_.size();) {
    size_t j = i;
    while (j < edges_.size() && edges_[j] == edges_[i]) ++j;
    if (j - i == 1) boundary_edges_.push_back(edges_[i]);
    i = j;
  }
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
}

// Diffusion and decay (implicit, stable for any D): the production already
// added to P is the explicit source; decay and diffusion are solved together.
bool Simulation::diffuse() {
  if (genome_.proteins.empty()) return true;
  compact();
  size_t n = live_.size();
  std::vector<double> x(n), y(n);
  for (size_t i = 0; i < n; ++i) {
    const double* p = org_.complex.position_data(live_[i]);
    x[i] = p[0];
    y[i] = p[1];
  }
  diffusion::Operator op = diffusion::build_operator_2d(x, y, triangles_);
  diffuser_.set_operator(op);
  std::vector<double> P(n), none;
  for (size_t p = 0; p < genome_.proteins.size(); ++p) {
    const GenomeSpec::Protein& spec = genome_.proteins[p];
    if (spec.diffusion == 0 && spec.decay == 0) continue;
    for (size_t i = 0; i < n; ++i) P[i] = org_.protein[p][live_[i]];
    diffusion::StepReport r = diffuser_.step(P, none, {spec.diffusion, spec.decay}, genome_.dt);
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(P[i]))
        return fail("proteins", "protein '" + spec.name + "' became non-finite in diffusion", live_[i]);
      org_.protein[p][live_[i]] = P[i];
    }
    (void)r;
  }
  return true;
}

// --- 5. physics: springs, area preservation, damping, active forces ---
bool Simulation::stage_physics() {
  Complex& k = org_.complex;
  org_.resize();
  compact();
  size_t n = live_.size();
  std::vector<double> x(n), y(n), vx(n), vy(n), m(n), r(n), fx(n), fy(n);
  for (size_t i = 0; i < n; ++i) {
    CellIndex c = live_[i];
    const double* p = k.position_data(c);
    x[i] = p[0];
    y[i] = p[1];
    vx[i] = org_.velocity[2 * c];
    vy[i] = org_.velocity[2 * c + 1];
    m[i] = std::max(org_.mass[c], 1e-9);
    r[i] = k.radius(c);
    // Cells born this step have no kernel output yet: no active force.
    fx[i] = c < move_[0].size() && std::isfinite(move_[0][c]) ? move_[0][c] : 0.0;
    fy[i] = c < move_[1].size() && std::isfinite(move_[1][c]) ? move_[1][c] : 0.0;
  }
  before_physics_.assign(k.cell_slots() * 2, 0.0);
  for (CellIndex c : live_) std::copy(k.position_data(c), k.position_data(c) + 2, &before_physics_[2 * c]);
  physics::Bodies<2> bodies{{x, y}, {vx, vy}, m, r, {fx, fy}};
  physics::Connectivity<2> conn{edges_, triangles_};
  physics::Params params;
  params.kd = genome_.spring;
  params.kv = genome_.volume;
  params.damping = genome_.damping;
  physics::StepReport rep = physics2_.step(bodies, conn, params, genome_.dt);
  if (rep.capped) return fail("physics", "the integrator needed more than its maximum number of sub-steps");
  // Collisions: boundary cells that entered a non-adjacent part of the
  // organism are pushed back out (momentum-conserving, spatial hashing).
  if (genome_.collisions && !boundary_edges_.empty()) {
    collision::Mesh mesh{x, y, r, boundary_edges_, triangles_};
    collision::resolve(collider_, mesh, x, y, vx, vy, m);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      return fail("physics", "a cell's position became non-finite (numerical blow-up)", live_[i]);
    CellIndex c = live_[i];
    double* p = k.position_data(c);
    p[0] = x[i];
    p[1] = y[i];
    org_.velocity[2 * c] = vx[i];
    org_.velocity[2 * c + 1] = vy[i];
  }
  return true;
}

double Simulation::elastic_energy() const {
  auto* self = const_cast<Simulation*>(this);
  self->compact();
  const Complex& k = org_.complex;
  size_t n = live_.size();
  std::vector<double> x(n), y(n), v(n, 0.0), m(n, 1.0), r(n);
  for (size_t i = 0; i < n; ++i) {
    const double* p = k.position_data(live_[i]);
    x[i] = p[0];
    y[i] = p[1];
    r[i] = k.radius(live_[i]);
  }
  std::vector<double> vy = v;
  physics::Bodies<2> bodies{{x, y}, {v, vy}, m, r, {}};
  physics::Connectivity<2> conn{edges_, triangles_};
  physics::Params params;
  params.kd = genome_.spring;
  params.kv = genome_.volume;
  params.damping = genome_.damping;
  return physics::Physics<2>::energy(bodies, conn, params).elastic();
}

// --- 6. mesh maintenance: Delaunay-ward flips; no inverted simplex survives ---
// A triangle that physics turned over is first repaired by edge exchange (the
// seed's Figure 24: a flip of one of its edges); what flips cannot repair
// gets its cells' positions from before the physics stage back, where every
// triangle was positive (their velocities are zeroed): the step is then a
// smaller one for those cells, never an invalid complex.
bool Simulation::stage_mesh() {
  Complex& k = org_.complex;
  if (k.dim() != 2) return true;
  topo2d::balance(k, 4);
  auto inverted = [&] {
    std::vector<SimplexIndex> bad;
    for (SimplexIndex s = 0; s < k.simplex_slots(); ++s)
      if (k.simplex_alive(s) && !(k.signed_volume(s) > 0)) bad.push_back(s);
    return bad;
  };
  std::vector<SimplexIndex> bad = inverted();
  for (int pass = 0; pass < 3 && !bad.empty(); ++pass) {
    for (SimplexIndex s : bad) {
      if (!k.simplex_alive(s) || k.signed_volume(s) > 0) continue;
      Simplex t = k.simplex(s);
      for (int e = 0; e < 3; ++e)
        if (topo2d::flip(k, t[static_cast<size_t>(e)], t[static_cast<size_t>((e + 1) % 3)])) break;
    }
    bad = inverted();
  }
  for (size_t guard = 0; !bad.empty() && guard <= k.cell_slots(); ++guard) {
    for (SimplexIndex s : bad) {
      for (int j = 0; j < 3; ++j) {
        CellIndex c = k.simplex(s)[static_cast<size_t>(j)];
        if (2 * static_cast<size_t>(c) + 1 >= before_physics_.size()) continue;
        std::copy(&before_physics_[2 * c], &before_physics_[2 * c] + 2, k.position_data(c));
        org_.velocity[2 * c] = org_.velocity[2 * c + 1] = 0;
      }
    }
    bad = inverted();
  }
  if (!bad.empty())
    return fail("mesh", "a simplex is inverted (signed measure " + std::to_string(k.signed_volume(bad[0])) +
                            ") and mesh maintenance could not repair it", k.simplex(bad[0])[0]);
  return true;
}

double Simulation::protein_amount(size_t p) const {
  std::vector<double> v = cell_volumes();
  double sum = 0;
  for (CellIndex c = 0; c < org_.complex.cell_slots(); ++c)
    if (org_.complex.alive(c)) sum += v[c] * org_.protein[p][c];
  return sum;
}

double Simulation::mean_radius() const {
  const Complex& k = org_.complex;
  double sum = 0;
  for (CellIndex c = 0; c < k.cell_slots(); ++c)
    if (k.alive(c)) sum += k.radius(c);
  return k.cell_count() ? sum / static_cast<double>(k.cell_count()) : 0.0;
}

uint64_t Simulation::state_hash() const {
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  const Complex& k = org_.complex;
  for (CellIndex c = 0; c < k.cell_slots(); ++c) {
    if (!k.alive(c)) continue;
    CellId id = k.id(c);
    double r = k.radius(c);
    mix(&id, sizeof id);
    mix(k.position_data(c), sizeof(double) * static_cast<size_t>(k.dim()));
    mix(&r, sizeof r);
    mix(&org_.tissue[c], sizeof(int32_t));
    for (const auto* arrays : {&org_.protein, &org_.state, &org_.gene})
      for (const auto& a : *arrays) mix(&a[c], sizeof(double));
  }
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s)
    if (k.simplex_alive(s)) mix(k.simplex(s).data(), sizeof(CellIndex) * static_cast<size_t>(k.simplex_size()));
  return h;
}

}  // namespace sds
