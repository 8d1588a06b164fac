// The 3D bodies of the step's dimension-specific stages (spec §5), Simulation members
// dispatched from simulation.cpp: connectivity, the P1 diffusion operator, division, physics
// with Physics<3> and Detector3 collisions, and mesh maintenance of the tetrahedra. The
// dimension-free parts (kernel inputs, the protein loop, growth, set/become) are shared.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim/parallel.h"
#include "sim/simulation.h"
#include "topology/topology2d.h"
#include "topology3d/topology3d.h"

namespace sds {

namespace {
using Clock = std::chrono::steady_clock;
}

// The connectivity, and the diffusion operator's CSR (its weights are updated in place every
// step from the positions).
void Simulation::rebuild_adjacency_3d() {
  adj3_.build(org_.complex, adj_, pool_.get());
  ++adjacency3_version_;
  operator_.cells = static_cast<int>(adj_.cells());
  operator_.row_start.assign(adj_.row_start.begin(), adj_.row_start.end());
  operator_.neighbour.assign(adj_.neighbour.begin(), adj_.neighbour.end());
  topology_changed_ = false;
}

// The proteins stage's operator: P1 finite-element weights on the step's tetrahedra.
void Simulation::update_operator_3d() {
  if (topology_changed_) rebuild_adjacency_3d();
  const Complex& k = org_.complex;
  const std::size_t n = adj_.cells();
  for (auto* v : {&cx_, &cy_, &cz_}) v->resize(n);
  each(pool_.get(), n, [&](std::size_t i) {
    const double* p = k.position_data(adj_.live[i]);
    cx_[i] = p[0];
    cy_[i] = p[1];
    cz_[i] = p[2];
  });
  const auto t0 = Clock::now();
  diffusion::update_operator_3d(cx_, cy_, cz_, adj3_.tets, adj3_.tet_start, adj3_.cell_tets, operator_,
                                operator3_scratch_, pool_.get(), adj3_.tet_offsets, adjacency3_version_);
  diffusion_stats_.update_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
}

// Division in 3D with the genome's direction, else along least resistance (topo3d::divide).
topo2d::Division Simulation::divide_3d(CellIndex c) {
  Complex& k = org_.complex;
  const Eigen::Vector3d dir(divdir_[0][c], divdir_[1][c], divdir_[2][c]);
  const double d2 = dir.squaredNorm();
  const topo3d::Division d = d2 > 0 && std::isfinite(d2) ? topo3d::divide(k, c, dir.normalized()) : topo3d::divide(k, c);
  topo2d::Division out;
  out.ok = d.ok;
  out.fore = d.fore;
  out.aft = d.aft;
  return out;
}

bool Simulation::kill_3d(CellIndex c) { return topo3d::kill(org_.complex, c); }

// --- 5. physics in 3D: edge springs, tetrahedron volumes, damping, active forces; then
// cells that entered a non-adjacent tetrahedron are pushed back (Detector3) ---
bool Simulation::stage_physics_3d() {
  Complex& k = org_.complex;
  org_.resize();
  if (topology_changed_) rebuild_adjacency_3d();
  const std::size_t n = adj_.cells();
  for (auto* v : {&cx_, &cy_, &cz_, &cvx_, &cvy_, &cvz_, &cmass_, &cradius_, &cfx_, &cfy_, &cfz_}) v->resize(n);
  std::vector<double>* pos[3] = {&cx_, &cy_, &cz_};
  std::vector<double>* vel[3] = {&cvx_, &cvy_, &cvz_};
  std::vector<double>* force[3] = {&cfx_, &cfy_, &cfz_};
  each(pool_.get(), n, [&](std::size_t i) {
    const CellIndex c = adj_.live[i];
    const double* p = k.position_data(c);
    for (std::size_t d = 0; d < 3; ++d) {
      (*pos[d])[i] = p[d];
      (*vel[d])[i] = org_.velocity[3 * c + d];
      // Cells born this step have no kernel output yet: no active force.
      (*force[d])[i] = c < move_[d].size() && std::isfinite(move_[d][c]) ? move_[d][c] : 0.0;
    }
    cmass_[i] = std::max(org_.mass[c], 1e-9);
    cradius_[i] = k.radius(c);
  });
  const std::size_t coordinates = k.cell_slots() * 3;
  before_physics_.resize(coordinates);
  if (coordinates) std::copy(k.position_data(0), k.position_data(0) + coordinates, before_physics_.begin());
  physics::Bodies<3> bodies{{cx_, cy_, cz_}, {cvx_, cvy_, cvz_}, cmass_, cradius_, {cfx_, cfy_, cfz_}};
  // (The connectivity's version: while no flip changes the tetrahedra, the per-incidence tables
  // are reused. No tetrahedron incidence: the 3D cell pass visits the tetrahedra by chunks.)
  physics::Connectivity<3> conn{adj_.edges,         adj3_.tets, adj_.row_start, adj_.cell_edges, {}, {},
                                adjacency3_version_, adj3_.tet_slot, adj_.neighbour};
  physics::Params params;
  params.kd = genome_.spring;
  params.kv = genome_.volume;
  params.damping = genome_.damping;
  // With one thread the serial force pass is cheaper (the same bits either way).
  physics3_.runner = threads_ > 1 ? pool_.get() : nullptr;
  const physics::StepReport rep = physics3_.step(bodies, conn, params, genome_.dt);
  physics_substeps_ += rep.substeps;
  physics_lists_reused_ += rep.lists_reused;
  if (rep.capped) return fail("physics", "the integrator needed more than its maximum number of sub-steps");
  if (genome_.collisions && n > 4) {
    collision::Mesh3 mesh{cx_, cy_, cz_, adj3_.tets};
    mesh.nbr_offset = adj_.row_start;  // the other corners of each cell's tetrahedra, sorted
    mesh.nbr_list = adj_.neighbour;
    mesh.topology = adjacency3_version_;  // the boundary faces change only with the tetrahedra
    // Only the boundary cells and their neighbours are tested against the tetrahedra
    // (Mesh3::tested): a deeper cell enters another part only after those did or through a
    // local fold, which the mesh stage repairs. Boundary cells alone were not enough: arms
    // pressed hard together pushed cells of the first interior layer in
    // (tests/surface/collision3d_test.cpp).
    collision_tested_.resize(n);
    for_chunks(pool_.get(), chunk_count(n), [&](std::size_t chunk) {
      const ChunkRange r = chunk_range(chunk, n);
      for (std::size_t i = r.begin; i < r.end; ++i) {
        std::uint8_t near = adj_.on_boundary[i];
        for (std::int32_t j = adj_.row_start[i]; j < adj_.row_start[i + 1] && !near; ++j)
          near = adj_.on_boundary[static_cast<std::size_t>(adj_.neighbour[static_cast<std::size_t>(j)])];
        collision_tested_[i] = near;
      }
    });
    mesh.tested = collision_tested_;
    collider3_.runner = pool_.get();
    collision::resolve(collider3_, mesh, {cx_, cy_, cz_}, {cvx_, cvy_, cvz_}, cmass_);
  }
  const std::size_t blown = first_where(pool_.get(), n, [&](std::size_t i) {
    return !std::isfinite(cx_[i]) || !std::isfinite(cy_[i]) || !std::isfinite(cz_[i]);
  });
  if (blown < n) return fail("physics", "a cell's position became non-finite (numerical blow-up)", adj_.live[blown]);
  each(pool_.get(), n, [&](std::size_t i) {
    const CellIndex c = adj_.live[i];
    double* p = k.position_data(c);
    for (std::size_t d = 0; d < 3; ++d) {
      p[d] = (*pos[d])[i];
      org_.velocity[3 * c + d] = (*vel[d])[i];
    }
  });
  return true;
}

// --- 6. mesh maintenance in 3D: no inverted or flat tetrahedron survives ---
// Tetrahedra physics turned over or flattened are first removed by bistellar flips
// (topo3d::repair_inverted); if some remain, the flips are undone and the corners of the bad
// tetrahedra get their positions from before the physics stage back (velocities zeroed), where
// every tetrahedron was positive — a smaller step for those cells, never an invalid complex —
// and are smoothed (topo3d::smooth_cell): a sliver put back as it was would be pressed over
// again by the next step's physics, and its corners would never move again. Then flips raise
// poor dihedral angles and bound the valence, and the corners of tetrahedra still under 12
// degrees are smoothed (topo3d::improve_quality).
bool Simulation::stage_mesh_3d() {
  Complex& k = org_.complex;
  std::vector<SimplexIndex>& bad = bad_tets_;
  // In slot order, from fixed chunks of slots (rarely any: one flag per chunk, then the list).
  std::vector<std::uint8_t>& chunk_bad = chunk_flags_;
  auto find_inverted = [&] {
    bad.clear();
    const std::size_t slots = k.simplex_slots(), chunks = chunk_count(slots);
    chunk_bad.assign(chunks, 0);
    for_chunks(pool_.get(), chunks, [&](std::size_t c) {
      const ChunkRange r = chunk_range(c, slots);
      for (std::size_t s = r.begin; s < r.end && !chunk_bad[c]; ++s)
        chunk_bad[c] = k.simplex_alive(SimplexIndex(s)) && !(k.signed_volume(SimplexIndex(s)) > 0);
    });
    for (std::size_t c = 0; c < chunks; ++c) {
      if (!chunk_bad[c]) continue;
      const ChunkRange r = chunk_range(c, slots);
      for (std::size_t s = r.begin; s < r.end; ++s)
        if (k.simplex_alive(SimplexIndex(s)) && !(k.signed_volume(SimplexIndex(s)) > 0)) bad.push_back(SimplexIndex(s));
    }
  };
  // The first look at the tetrahedra is also the quality stage's scan: when none is inverted
  // (nearly every step) the positions and tetrahedra stay as they are until improve_quality,
  // which then starts from this scan's poor tetrahedra instead of reading every one again.
  topo3d::QualityOptions quality;
  quality.runner = pool_.get();
  quality.summary = false;  // the step only needs to know whether it flipped
  quality.smooth_below_deg = 12;
  quality.smooth_boundary = true;
  topo3d::scan_tetrahedra(k, quality.min_dihedral_deg, pool_.get(), tet_scan_);
  bad.assign(tet_scan_.inverted.begin(), tet_scan_.inverted.end());
  const bool scanned = bad.empty();
  if (!bad.empty()) {
    Complex before_flips = k;
    topology_changed_ = true;
    topo3d::repair_inverted(k, 3, pool_.get());
    find_inverted();
    if (!bad.empty()) {
      k = std::move(before_flips);
      find_inverted();
    }
  }
  for (std::size_t guard = 0; !bad.empty() && guard <= k.cell_slots(); ++guard) {
    for (SimplexIndex s : bad)
      for (std::size_t j = 0; j < 4; ++j) {
        const CellIndex c = k.simplex(s)[j];
        if (3 * static_cast<std::size_t>(c) + 2 >= before_physics_.size()) continue;
        std::copy(&before_physics_[3 * c], &before_physics_[3 * c] + 3, k.position_data(c));
        org_.velocity[3 * c] = org_.velocity[3 * c + 1] = org_.velocity[3 * c + 2] = 0;
        restored_.push_back(c);
      }
    find_inverted();
  }
  count_restores();  // restored_ is now each restored cell once, in slot order
  for (int it = 0; it < 2 && !restored_.empty(); ++it)
    for (CellIndex c : restored_) topo3d::smooth_cell(k, c, true);
  if (!bad.empty())
    return fail("mesh", "a tetrahedron is inverted (signed volume " + std::to_string(k.signed_volume(bad[0])) +
                            ") and mesh maintenance could not repair it", k.simplex(bad[0])[0]);
  if (scanned) quality.scan = &tet_scan_;
  const topo3d::QualityStats q = topo3d::improve_quality(k, quality);
  if (q.flips > 0) topology_changed_ = true;
  return true;
}

double Simulation::elastic_energy_3d() const {
  Adjacency adj;
  Adjacency3 adj3;
  adj3.build(org_.complex, adj);
  const Complex& k = org_.complex;
  const std::size_t n = adj.cells();
  std::vector<double> x(n), y(n), z(n), r(n), m(n, 1.0), vx(n, 0.0), vy(n, 0.0), vz(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = k.position_data(adj.live[i]);
    x[i] = p[0];
    y[i] = p[1];
    z[i] = p[2];
    r[i] = k.radius(adj.live[i]);
  }
  physics::Bodies<3> bodies{{x, y, z}, {vx, vy, vz}, m, r, {}};
  physics::Connectivity<3> conn{adj.edges, adj3.tets, {}, {}, {}, {}};
  physics::Params params;
  params.kd = genome_.spring;
  params.kv = genome_.volume;
  params.damping = genome_.damping;
  return physics::Physics<3>::energy(bodies, conn, params).elastic();
}

}  // namespace sds
