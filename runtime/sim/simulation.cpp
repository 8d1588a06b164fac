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

// Sizes k arrays of n entries each, keeping their capacity (no clearing: every entry is
// written before it is read).
template <class T>
void fit(std::vector<std::vector<T>>& v, size_t k, size_t n) {
  v.resize(k);
  for (auto& a : v) a.resize(n);
}
template <class P, class T>
void pointers(std::vector<P>& out, std::vector<std::vector<T>>& v) {
  out.clear();
  for (auto& a : v) out.push_back(a.data());
}
}  // namespace

Simulation::Simulation(GenomeSpec genome, Organism organism, int threads)
    : pool_(std::make_unique<ThreadPool>(std::max(1, threads))),
      genome_(std::move(genome)),
      org_(std::move(organism)),
      threads_(std::max(1, threads)) {
  org_.resize(genome_.proteins.size(), genome_.states.size(), genome_.genes.size());
  diffuser_.runner = pool_.get();
  collider_.runner = pool_.get();
  // With one thread the passes run inline (same bits either way).
  physics2_.runner = threads_ > 1 ? pool_.get() : nullptr;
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

void Simulation::rebuild_adjacency() {
  if (org_.complex.dim() == 3) return rebuild_adjacency_3d();  // --- 3D ---
  adj_.build(org_.complex);
  const size_t n = adj_.cells();
  operator_.cells = static_cast<int>(n);
  operator_.row_start.assign(adj_.row_start.begin(), adj_.row_start.end());
  operator_.neighbour.assign(adj_.neighbour.begin(), adj_.neighbour.end());
  diffusion::index_incidence_2d(adj_.triangles, adj_.triangle_start, adj_.cell_triangles, operator_, incidence_places_,
                                pool_.get());
  boundary_slots_.clear();
  for (size_t i = 0; i < n; ++i)
    if (adj_.on_boundary[i]) boundary_slots_.push_back(adj_.live[i]);
  boundary_current_ = true;
  topology_changed_ = false;
  ++adjacency_version_;
}

void Simulation::count_restores() {
  if (restored_.empty()) return;
  std::sort(restored_.begin(), restored_.end());
  restored_.erase(std::unique(restored_.begin(), restored_.end()), restored_.end());
  if (position_restores_.first_step < 0) {
    position_restores_.first_step = step_;
    position_restores_.first_cell = org_.complex.id(restored_.front());
  }
  ++position_restores_.steps;
  position_restores_.cells += static_cast<int64_t>(restored_.size());
}

void Simulation::accumulate_cell_volumes(std::vector<double>& v, std::vector<double>& shares) const {
  // Each simplex's share once per simplex, then each cell's shares gathered per cell (in its
  // incidence order), both split over threads.
  const Complex& k = org_.complex;
  v.resize(k.cell_slots());
  shares.resize(k.simplex_slots());
  const double share = 1.0 / k.simplex_size();
  each(pool_.get(), k.simplex_slots(), [&](size_t s) {
    if (k.simplex_alive(static_cast<SimplexIndex>(s)))
      shares[s] = std::fabs(k.signed_volume(static_cast<SimplexIndex>(s))) * share;
  });
  each(pool_.get(), k.cell_slots(), [&](size_t c) {
    double sum = 0;
    if (k.alive(static_cast<CellIndex>(c)))
      for (SimplexIndex s : k.incident(static_cast<CellIndex>(c))) sum += shares[s];
    v[c] = sum;
  });
}

std::vector<double> Simulation::cell_volumes() const {
  std::vector<double> v, shares;
  accumulate_cell_volumes(v, shares);
  return v;
}

// --- 1. kernel: every cell runs the genome on the state at the start of the step ---
bool Simulation::stage_kernel() {
  Complex& k = org_.complex;
  org_.resize();
  const size_t n = k.cell_slots();
  const int dim = k.dim();
  // The previous step's divisions, deaths or flips changed the complex: one linear rebuild.
  if (dim == 2 && (topology_changed_ || adj_.cells() != k.cell_count() || adj_.triangles.size() != k.simplex_count()))
    rebuild_adjacency();
  if (dim == 3 && (topology_changed_ || adj_.cells() != k.cell_count())) rebuild_adjacency_3d();  // --- 3D ---
  for (auto* v : {&x_, &y_, &z_, &radius_}) v->resize(n);
  // Positions and radii change every step (parallel copy); ids, boundary flags and the
  // neighbour lists only when the connectivity was rebuilt.
  each(pool_.get(), n, [&](size_t slot) {
    const auto c = static_cast<CellIndex>(slot);
    if (!k.alive(c)) {
      x_[c] = y_[c] = z_[c] = radius_[c] = 0;
      return;
    }
    const double* p = k.position_data(c);
    x_[c] = p[0];
    y_[c] = p[1];
    z_[c] = dim == 3 ? p[2] : 0.0;
    radius_[c] = k.radius(c);
  });
  // The cells' volumes only for a genome that reads `volume` (two passes over the simplices).
  if (genome_.reads_volume) accumulate_cell_volumes(volume_, simplex_share_);
  else volume_.resize(n);  // zeros: never written
  const uint64_t connectivity = adjacency_version_ + adjacency3_version_;  // either one's rebuilds
  if (kernel_adjacency_ != connectivity || nbr_begin_.size() != n + 1) {
    kernel_adjacency_ = connectivity;
    boundary_.resize(n);
    ids_.resize(n);
    nbr_begin_.resize(n + 1);
    nbr_begin_[0] = 0;
    // adj_ is the 2D or the 3D (adjacency3d) connectivity: the same compact arrays (live cells
    // in slot order). Row lengths, their prefix sums, then the rows, in parallel.
    auto compact = [&](size_t c) -> int32_t {
      return c < adj_.compact_of.size() && k.alive(static_cast<CellIndex>(c)) ? adj_.compact_of[c] : -1;
    };
    each(pool_.get(), n, [&](size_t c) {
      const int32_t i = compact(c);
      nbr_begin_[c + 1] = i < 0 ? 0 : adj_.row_start[static_cast<size_t>(i) + 1] - adj_.row_start[static_cast<size_t>(i)];
    });
    for (size_t c = 0; c < n; ++c) nbr_begin_[c + 1] += nbr_begin_[c];
    nbr_index_.resize(static_cast<size_t>(nbr_begin_[n]));
    each(pool_.get(), n, [&](size_t c) {
      const int32_t i = compact(c);
      if (i < 0) {
        ids_[c] = 0;
        boundary_[c] = 0;
        return;
      }
      ids_[c] = k.id(static_cast<CellIndex>(c));
      boundary_[c] = adj_.on_boundary[static_cast<size_t>(i)];
      int32_t* out = nbr_index_.data() + nbr_begin_[c];
      for (int32_t e = adj_.row_start[static_cast<size_t>(i)]; e < adj_.row_start[static_cast<size_t>(i) + 1]; ++e)
        *out++ = static_cast<int32_t>(adj_.live[static_cast<size_t>(adj_.neighbour[static_cast<size_t>(e)])]);
    });
  }
  size_t P = genome_.proteins.size(), S = genome_.states.size(), G = genome_.genes.size(), F = genome_.fields.size();
  fit(gene_out_, G, n);
  fit(rate_, P, n);
  fit(field_, F, n);
  fit(state_val_, S, n);
  fit(protein_val_, P, n);
  fit(state_set_, S, n);
  fit(protein_set_, P, n);
  growth_.resize(n);
  for (int c = 0; c < 3; ++c) {
    move_[c].resize(n);
    divdir_[c].resize(n);
  }
  die_.resize(n);
  divide_.resize(n);
  become_.resize(n);

  pointers(in_protein_, org_.protein);
  pointers(in_state_, org_.state);
  pointers(in_gene_, org_.gene);
  SdsCells cells{};
  cells.x = x_.data();
  cells.y = y_.data();
  cells.z = z_.data();
  cells.radius = radius_.data();
  cells.mass = org_.mass.data();
  cells.volume = volume_.data();
  cells.age = org_.age.data();
  cells.generation = org_.generation.data();
  cells.tissue = org_.tissue.data();
  cells.on_boundary = boundary_.data();
  cells.id = ids_.data();
  cells.protein = in_protein_.data();
  cells.state = in_state_.data();
  cells.gene_prev = in_gene_.data();
  cells.nbr_begin = nbr_begin_.data();
  cells.nbr_index = nbr_index_.data();
  SdsGlobals globals{genome_.params.data(), time_, genome_.dt, genome_.seed, static_cast<uint64_t>(step_)};
  pointers(out_gene_, gene_out_);
  pointers(out_rate_, rate_);
  pointers(out_field_, field_);
  pointers(out_state_, state_val_);
  pointers(out_protein_, protein_val_);
  pointers(out_state_set_, state_set_);
  pointers(out_protein_set_, protein_set_);
  SdsOutputs out{};
  out.gene_activity = out_gene_.data();
  out.protein_rate = out_rate_.data();
  out.field = out_field_.data();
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
  out.state_value = out_state_.data();
  out.state_set = out_state_set_.data();
  out.protein_value = out_protein_.data();
  out.protein_set = out_protein_set_.data();

  // Fixed ranges of cell slots (the results do not depend on which thread runs which).
  for_chunks(pool_.get(), chunk_count(n), [&](size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    genome_.kernel(&cells, &globals, &out, static_cast<int64_t>(r.begin), static_cast<int64_t>(r.end));
  });
  for (size_t g = 0; g < G; ++g) {
    const std::vector<double>& a = gene_out_[g];
    const size_t c = first_where(pool_.get(), n, [&](size_t i) { return !std::isfinite(a[i]) && k.alive(static_cast<CellIndex>(i)); });
    if (c < n) return fail("kernel", "gene '" + genome_.genes[g] + "' has a non-finite activity", static_cast<int64_t>(c));
  }
  // This step's activities are what gene names read next step.
  for (size_t g = 0; g < G; ++g) org_.gene[g].swap(gene_out_[g]);
  return true;
}

// --- 2. proteins: production/consumption, then diffusion and decay ---
// Diffusion and decay are implicit (stable for any D): the production added to P is the
// explicit source; decay and diffusion are solved together on the compact cells.
bool Simulation::stage_proteins() {
  Complex& k = org_.complex;
  const double dt = genome_.dt;
  bool transport = false, diffusion = false;  // some protein decays or diffuses / diffuses
  for (const GenomeSpec::Protein& spec : genome_.proteins) {
    transport |= spec.diffusion != 0 || spec.decay != 0;
    diffusion |= spec.diffusion != 0;
  }
  if (transport && k.dim() == 3) update_operator_3d();  // --- 3D ---
  else if (transport && topology_changed_) rebuild_adjacency();
  if (diffusion && k.dim() == 2) {  // decay alone needs no operator (the solve is per cell)
    const size_t n = adj_.cells();
    cx_.resize(n);
    cy_.resize(n);
    each(pool_.get(), n, [&](size_t i) {
      const double* p = k.position_data(adj_.live[i]);
      cx_[i] = p[0];
      cy_[i] = p[1];
    });
    const auto t0 = Clock::now();
    diffusion::update_operator_2d(cx_, cy_, adj_.triangles, adj_.triangle_start, adj_.cell_triangles,
                                  incidence_places_, operator_, operator_scratch_, pool_.get());
    diffusion_stats_.update_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  protein_last_.resize(genome_.proteins.size());
  protein_last_id_.resize(k.cell_slots(), kNoId);
  const size_t proteins = genome_.proteins.size(), n = adj_.cells();
  for (auto* v : {&cvalue_, &crate_, &cguess_}) v->resize(proteins);
  systems_.clear();
  system_protein_.clear();
  for (size_t p = 0; p < proteins; ++p) {
    const GenomeSpec::Protein& spec = genome_.proteins[p];
    std::vector<double>& P = org_.protein[p];
    std::vector<double>& last = protein_last_[p];
    last.resize(k.cell_slots());
    const std::vector<double>& rate = rate_[p];
    // The first live cell with a non-finite rate (cell_slots() if none), and the failure naming it.
    auto first_bad_rate = [&] {
      return first_where(pool_.get(), k.cell_slots(), [&](size_t c) {
        return !std::isfinite(rate[c]) && k.alive(static_cast<CellIndex>(c));
      });
    };
    auto fail_rate = [&](size_t bad) {
      return fail("proteins", "protein '" + spec.name + "' has a non-finite rate", static_cast<int64_t>(bad));
    };
    if (spec.diffusion == 0 && spec.decay == 0) {
      if (const size_t bad = first_bad_rate(); bad < k.cell_slots()) return fail_rate(bad);
      each(pool_.get(), k.cell_slots(), [&](size_t c) {
        if (k.alive(static_cast<CellIndex>(c))) P[c] = std::min(1.0, std::max(0.0, P[c] + dt * rate[c]));
      });
      continue;
    }
    const bool iterative = spec.diffusion != 0;  // decay alone is solved per cell: no first iterate
    std::vector<double>&value = cvalue_[p], &crate = crate_[p], &guess = cguess_[p];
    value.resize(n);
    crate.resize(n);
    guess.resize(iterative ? n : 0);
    const size_t chunks = chunk_count(n);
    chunk_flags_.assign(chunks, 0);
    for_chunks(pool_.get(), chunks, [&](size_t chunk) {
      const ChunkRange r = chunk_range(chunk, n);
      bool finite = true;
      for (size_t i = r.begin; i < r.end; ++i) {
        const CellIndex c = adj_.live[i];
        value[i] = P[c];
        crate[i] = rate[c];
        finite &= std::isfinite(rate[c]);
        if (iterative) guess[i] = protein_last_id_[c] == k.id(c) ? 2 * P[c] - last[c] : P[c];
      }
      chunk_flags_[chunk] = !finite;
    });
    // (the gather saw a non-finite rate: find the first one)
    if (std::find(chunk_flags_.begin(), chunk_flags_.end(), 1) != chunk_flags_.end()) return fail_rate(first_bad_rate());
    systems_.push_back({value, crate, {spec.diffusion, spec.decay}, guess});
    system_protein_.push_back(p);
  }
  // Every protein that moves or decays in one joint solve: the operator is read once per pass
  // for all of them (each protein's result is what a solve of its own gives, to the bit).
  system_reports_.resize(systems_.size());
  const auto t0 = Clock::now();
  diffuser_.step(operator_, systems_, dt, system_reports_);
  diffusion_stats_.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  for (size_t s = 0; s < systems_.size(); ++s) {
    const size_t p = system_protein_[s];
    const diffusion::StepReport& report = system_reports_[s];
    diffusion_stats_.bytes += report.bytes;
    diffusion_stats_.iterations += report.iterations;
    ++diffusion_stats_.solves;
    diffusion_stats_.worst_residual = std::max(diffusion_stats_.worst_residual, report.residual);
    if (!(report.residual <= DiffusionStats::kUnconverged)) ++diffusion_stats_.unconverged;
    const std::vector<double>& value = cvalue_[p];
    if (report.non_finite_cells > 0) {  // (the solver's values are clamped: only NaN is not finite)
      const size_t bad_value = first_where(pool_.get(), n, [&](size_t i) { return !std::isfinite(value[i]); });
      return fail("proteins", "protein '" + genome_.proteins[p].name + "' became non-finite in diffusion",
                  adj_.live[bad_value]);
    }
    std::vector<double>& P = org_.protein[p];
    std::vector<double>& last = protein_last_[p];
    each(pool_.get(), n, [&](size_t i) {
      const CellIndex c = adj_.live[i];
      last[c] = P[c];
      P[c] = value[i];  // the solver leaves it in [0, 1]
    });
  }
  each(pool_.get(), k.cell_slots(), [&](size_t c) {
    protein_last_id_[c] = k.alive(static_cast<CellIndex>(c)) ? k.id(static_cast<CellIndex>(c)) : kNoId;
  });
  return true;
}

// --- 3. growth: dr/dt from active genes; mass follows volume ---
bool Simulation::stage_growth() {
  Complex& k = org_.complex;
  const size_t n = k.cell_slots();
  const size_t bad = first_where(pool_.get(), n, [&](size_t c) {
    return k.alive(static_cast<CellIndex>(c)) && !std::isfinite(growth_[c]);
  });
  if (bad < n) return fail("growth", "non-finite growth rate", static_cast<int64_t>(bad));
  each(pool_.get(), n, [&](size_t slot) {
    const auto c = static_cast<CellIndex>(slot);
    if (!k.alive(c)) return;
    const double r = std::max(1e-3, k.radius(c) + genome_.dt * growth_[c]);
    k.set_radius(c, r);
    org_.mass[c] = cell_mass(k.dim(), r);
    org_.age[c] += genome_.dt;
  });
  return true;
}

// --- 4. actions, in increasing cell id: die, divide, become, set ---
// A cell's set/become touch only that cell, so they are applied in one pass over the
// slots; death and division change the complex and run in increasing cell id (only the
// cells that ask are sorted). A cell that asks to die does nothing else.
// Any topological operation added here must set topology_changed_.
void Simulation::refused(int64_t& counter, CellId cell) {
  if (action_counts_.first_refused_step < 0) {
    action_counts_.first_refused_step = step_;
    action_counts_.first_refused_cell = cell;
  }
  ++counter;
}

bool Simulation::stage_actions() {
  Complex& k = org_.complex;
  const size_t S = genome_.states.size(), P = genome_.proteins.size(), T = genome_.tissues.size();
  acting_.clear();
  for (CellIndex c = 0; c < k.cell_slots(); ++c) {
    if (!k.alive(c)) continue;
    if (die_[c] || divide_[c]) acting_.push_back({k.id(c), c});
    if (die_[c]) continue;
    for (size_t s = 0; s < S; ++s)
      if (state_set_[s][c]) org_.state[s][c] = state_val_[s][c];
    for (size_t p = 0; p < P; ++p)
      if (protein_set_[p][c]) org_.protein[p][c] = std::min(1.0, std::max(0.0, protein_val_[p][c]));
    if (become_[c] >= 0 && static_cast<size_t>(become_[c]) < T) org_.tissue[c] = become_[c];
  }
  std::sort(acting_.begin(), acting_.end());
  for (const auto& [id, c] : acting_) {
    // The slot may have been freed and reused by a daughter earlier in this pass.
    if (!k.alive(c) || k.id(c) != id) continue;
    if (die_[c]) {
      if (k.cell_count() <= 1) continue;  // the last cell stays: an organism of none is no run
      topology_changed_ = true;
      boundary_current_ = false;
      const CellId who = k.id(c);
      const bool killed = k.dim() == 3 ? kill_3d(c)  // --- 3D ---
                                       : topo2d::kill(k, c);
      if (killed) ++action_counts_.deaths;
      else refused(action_counts_.refused_deaths, who);
      continue;
    }
    if (static_cast<int64_t>(k.cell_count()) + 1 > genome_.max_cells)
      return fail("actions", "division would exceed world.max_cells = " + std::to_string(genome_.max_cells), c);
    Eigen::Vector2d dir(divdir_[0][c], divdir_[1][c]);
    topology_changed_ = true;
    boundary_current_ = false;
    const CellId mother = k.id(c);
    topo2d::Division d = k.dim() == 3 ? divide_3d(c)  // --- 3D ---
                         : dir.squaredNorm() > 0 && std::isfinite(dir.squaredNorm())
                             ? topo2d::divide(k, c, dir.normalized())
                             : topo2d::divide(k, c);
    if (!d.ok) refused(action_counts_.refused_divisions, mother);
    if (d.ok) {
      ++action_counts_.divisions;
      org_.inherit(d.aft, d.fore);
      for (CellIndex daughter : {d.aft, d.fore}) {
        org_.generation[daughter] += 1;
        org_.age[daughter] = 0;
        org_.mass[daughter] = cell_mass(k.dim(), k.radius(daughter));
      }
      // The new cell has no kernel output of its own yet: no active force, no action.
      if (d.fore < move_[0].size()) {
        move_[0][d.fore] = move_[1][d.fore] = move_[2][d.fore] = 0;
        die_[d.fore] = divide_[d.fore] = 0;
      }
    }
  }
  org_.resize();
  return true;
}

// --- 5. physics: springs, area preservation, damping, active forces ---
bool Simulation::stage_physics() {
  if (org_.complex.dim() == 3) return stage_physics_3d();  // --- 3D ---
  Complex& k = org_.complex;
  org_.resize();
  if (topology_changed_) rebuild_adjacency();
  const size_t n = adj_.cells();
  for (auto* v : {&cx_, &cy_, &cvx_, &cvy_, &cmass_, &cradius_, &cfx_, &cfy_}) v->resize(n);
  // The live cells' positions before the physics, by slot, for the mesh stage's restore.
  before_physics_.resize(k.cell_slots() * 2);
  each(pool_.get(), n, [&](size_t i) {
    CellIndex c = adj_.live[i];
    const double* p = k.position_data(c);
    cx_[i] = before_physics_[2 * c] = p[0];
    cy_[i] = before_physics_[2 * c + 1] = p[1];
    cvx_[i] = org_.velocity[2 * c];
    cvy_[i] = org_.velocity[2 * c + 1];
    cmass_[i] = std::max(org_.mass[c], 1e-9);
    cradius_[i] = k.radius(c);
    // Cells born this step have no kernel output yet: no active force.
    cfx_[i] = c < move_[0].size() && std::isfinite(move_[0][c]) ? move_[0][c] : 0.0;
    cfy_[i] = c < move_[1].size() && std::isfinite(move_[1][c]) ? move_[1][c] : 0.0;
  });
  physics::Bodies<2> bodies{{cx_, cy_}, {cvx_, cvy_}, cmass_, cradius_, {cfx_, cfy_}};
  // The adjacency's version names its lists: while the topology stays, the physics reuses the
  // per-incidence tables it built from them.
  physics::Connectivity<2> conn{adj_.edges,      adj_.triangles,     adj_.row_start,
                                adj_.cell_edges, adj_.triangle_start, adj_.cell_triangles,
                                adjacency_version_, {}, adj_.neighbour};
  physics::Params params;
  params.kd = genome_.spring;
  params.kv = genome_.volume;
  params.damping = genome_.damping;
  physics::StepReport rep = physics2_.step(bodies, conn, params, genome_.dt);
  physics_substeps_ += rep.substeps;
  physics_lists_reused_ += rep.lists_reused;
  if (rep.capped) return fail("physics", "the integrator needed more than its maximum number of sub-steps");
  // Collisions: boundary cells that entered a non-adjacent part of the
  // organism are pushed back out (momentum-conserving, spatial hashing).
  if (genome_.collisions && !adj_.boundary_edges.empty()) {
    collision::Mesh mesh{cx_, cy_, cradius_, adj_.boundary_edges, adj_.triangles, adjacency_version_};
    collision::resolve(collider_, mesh, cx_, cy_, cvx_, cvy_, cmass_);
  }
  const size_t blown = first_where(pool_.get(), n, [&](size_t i) { return !std::isfinite(cx_[i]) || !std::isfinite(cy_[i]); });
  if (blown < n) return fail("physics", "a cell's position became non-finite (numerical blow-up)", adj_.live[blown]);
  each(pool_.get(), n, [&](size_t i) {
    CellIndex c = adj_.live[i];
    double* p = k.position_data(c);
    p[0] = cx_[i];
    p[1] = cy_[i];
    org_.velocity[2 * c] = cvx_[i];
    org_.velocity[2 * c + 1] = cvy_[i];
  });
  return true;
}

double Simulation::elastic_energy() const {
  if (org_.complex.dim() == 3) return elastic_energy_3d();  // --- 3D ---
  Adjacency adj;
  adj.build(org_.complex);
  const Complex& k = org_.complex;
  size_t n = adj.cells();
  std::vector<double> x(n), y(n), v(n, 0.0), m(n, 1.0), r(n);
  for (size_t i = 0; i < n; ++i) {
    const double* p = k.position_data(adj.live[i]);
    x[i] = p[0];
    y[i] = p[1];
    r[i] = k.radius(adj.live[i]);
  }
  std::vector<double> vy = v;
  physics::Bodies<2> bodies{{x, y}, {v, vy}, m, r, {}};
  physics::Connectivity<2> conn{adj.edges, adj.triangles};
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
// Any topological operation added here must set topology_changed_.
bool Simulation::stage_mesh() {
  Complex& k = org_.complex;
  restored_.clear();
  if (k.dim() == 3) return stage_mesh_3d();  // --- 3D ---
  auto inverted = [&] {  // a parallel scan for the first, then the list in slot order
    std::vector<SimplexIndex> bad;
    const size_t slots = k.simplex_slots();
    auto is_bad = [&](size_t s) {
      return k.simplex_alive(static_cast<SimplexIndex>(s)) && !(k.signed_volume(static_cast<SimplexIndex>(s)) > 0);
    };
    for (size_t s = first_where(pool_.get(), slots, is_bad); s < slots; ++s)
      if (is_bad(s)) bad.push_back(static_cast<SimplexIndex>(s));
    return bad;
  };
  // Then, on the valid complex (runtime/topology maintain()): flat triangles, movement by edge
  // exchange for the cells with an active force this step, valence bounds, and Delaunay flips
  // with hysteresis on the edges of moving cells. Every flip makes positive triangles only.
  // Its pass over the triangles is also the check for inverted ones: it stops before changing
  // anything if there are some (nearly never), which are repaired here first, then it runs again.
  const size_t move_slots = std::min(move_[0].size(), move_[1].size());
  auto maintain = [&] {
    return topo2d::maintain(k, move_[0].data(), move_[1].data(), move_slots, {}, pool_.get(),
                            boundary_current_ ? &boundary_slots_ : nullptr, /*count_folds=*/false,
                            /*stop_if_inverted=*/true);
  };
  auto flipped = [](const topo2d::MaintenanceReport& m) {
    return m.inverted_flips + m.move_flips + m.flat_flips + m.valence_flips + m.delaunay_flips > 0;
  };
  if (const topo2d::MaintenanceReport first = maintain(); !first.stopped) {
    if (flipped(first)) topology_changed_ = true;
    return true;
  }
  std::vector<SimplexIndex> bad = inverted();
  if (!bad.empty()) {
    // Edge exchange first; if it cannot repair every inverted triangle, the flips are undone
    // (the complex as physics left it comes back) so that the positions restored below meet
    // the topology they were valid for: restoring them all is then always a valid complex.
    Complex before_flips = k;
    if (topo2d::repair_inverted(k) > 0) topology_changed_ = true;
    bad = inverted();
    if (!bad.empty()) {
      k = std::move(before_flips);
      bad = inverted();
    }
  }
  for (size_t guard = 0; !bad.empty() && guard <= k.cell_slots(); ++guard) {
    for (SimplexIndex s : bad) {
      for (int j = 0; j < 3; ++j) {
        CellIndex c = k.simplex(s)[static_cast<size_t>(j)];
        if (2 * static_cast<size_t>(c) + 1 >= before_physics_.size()) continue;
        std::copy(&before_physics_[2 * c], &before_physics_[2 * c] + 2, k.position_data(c));
        org_.velocity[2 * c] = org_.velocity[2 * c + 1] = 0;
        restored_.push_back(c);
      }
    }
    bad = inverted();
  }
  count_restores();
  if (!bad.empty())
    return fail("mesh", "a simplex is inverted (signed measure " + std::to_string(k.signed_volume(bad[0])) +
                            ") and mesh maintenance could not repair it", k.simplex(bad[0])[0]);
  if (flipped(maintain())) topology_changed_ = true;  // (no inverted triangle now: it does not stop)
  return true;
}

double Simulation::protein_amount(size_t p) const {
  // Σ V_i P_i with the diffusion solver's own dual measure of the current geometry (the
  // amount the protein stage conserves): mixed Voronoi areas in 2D; in 3D a quarter of each
  // incident tetrahedron, which is also what cell_volumes() gives.
  const Complex& k = org_.complex;
  if (k.dim() != 2) {
    std::vector<double> v = cell_volumes();
    double sum = 0;
    for (CellIndex c = 0; c < k.cell_slots(); ++c)
      if (k.alive(c)) sum += v[c] * org_.protein[p][c];
    return sum;
  }
  std::vector<CellIndex> live = k.cells();
  std::vector<int32_t> compact(k.cell_slots(), -1);
  std::vector<double> x(live.size()), y(live.size());
  for (size_t i = 0; i < live.size(); ++i) {
    compact[live[i]] = static_cast<int32_t>(i);
    x[i] = k.position_data(live[i])[0];
    y[i] = k.position_data(live[i])[1];
  }
  std::vector<std::array<int32_t, 3>> triangles;
  triangles.reserve(k.simplex_count());
  for (SimplexIndex s : k.simplices()) {
    const Simplex& t = k.simplex(s);
    triangles.push_back({compact[t[0]], compact[t[1]], compact[t[2]]});
  }
  const diffusion::Operator op = diffusion::build_operator_2d(x, y, triangles);
  double sum = 0;
  for (size_t i = 0; i < live.size(); ++i) sum += op.volume[i] * org_.protein[p][live[i]];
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
