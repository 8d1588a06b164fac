// Physics of the cells (spec §5 step 5, seed §4.3.1): Newtonian point masses with damping
// under edge springs, simplex area/volume preservation and active forces; plain arrays in.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/parallel.h"

namespace sds::physics {

// The cells' state as structure-of-arrays views; Dim = 2 (x, y) or 3 (x, y, z).
template <int Dim>
struct Bodies {
  std::array<std::span<double>, Dim> position;
  std::array<std::span<double>, Dim> velocity;
  std::span<const double> mass;    // > 0
  std::span<const double> radius;  // > 0; the rest length of edge ab is r_a + r_b
  std::array<std::span<const double>, Dim> active_force;  // `move` forces; empty spans = none
};

// The complex's connectivity: every edge once, every simplex with positive orientation
// (counter-clockwise triangles, positively oriented tetrahedra).
template <int Dim>
struct Connectivity {
  std::span<const std::array<std::int32_t, 2>> edges;
  std::span<const std::array<std::int32_t, Dim + 1>> simplices;
  // Optional incidence (built by step() when absent): cell i's edges in increasing edge order,
  // cell_edges[cell_edge_start[i] .. cell_edge_start[i + 1]), each 2·edge + (1 if i is the
  // edge's second cell), and its simplices in increasing order, cell_simplices[...], each
  // (Dim + 1)·simplex + corner (read in 2D only). Forces are computed per edge and per simplex and
  // summed per cell in the order the serial pass adds them: the same bits for any thread count.
  std::span<const std::int32_t> cell_edge_start, cell_edges, cell_simplex_start, cell_simplices;
  // Optional: non-zero names these exact lists (the same version must never be given for other
  // lists). A step() whose version is the last step()'s reuses the per-incidence tables it built
  // from them (StepReport::lists_reused; the same bits either way).
  std::uint64_t version = 0;
  // Optional: a key >= 0 per simplex that stays with it while it lives (the complex's simplex
  // slot). The preferred measures are then cached per key rather than per position in the list,
  // so a list that shifted (a flip elsewhere) still finds them. The same values either way.
  std::span<const std::int32_t> simplex_keys;
  // Optional: per edge incidence (cell_edges' layout) the edge's other cell, as the sim's
  // neighbour rows are (cell_edges holds the k-th neighbour's edge); else gathered from edges.
  std::span<const std::int32_t> edge_others;
};

// Cell i's edges and simplex corners (see Connectivity's incidence fields).
struct Incidence {
  std::span<const std::int32_t> edge_start, edges, simplex_start, simplices;
};

// The sub-step is h = safety / sqrt(λ̄), λ̄ a guaranteed bound on λ_max(M⁻¹H); velocity Verlet is
// stable below 2 / sqrt(λ_max), so these are margins for accuracy, measured:
// - 2D, 0.8: the largest tried at which a damped, perturbed lattice's energy still never rises
//   over a step (at 1.0 it rose 0.35% in a step at damping 0.1; tests/sim/physics_test.cpp).
// - 3D, 0.5: at 0.8 the collision response, which runs once per step after the physics, let a
//   cell of a U's arm pressed hard (force 1.5) into the other arm
//   (tests/surface/collision3d_test.cpp).
inline constexpr double kSafety2D = 0.8, kSafety3D = 0.5;

struct Params {
  double kd = 1;       // edge stiffness in kd (|e| − (r_a + r_b))²
  double kv = 1;       // simplex stiffness in kv (vol − vol*)²
  double damping = 1;  // velocity damping rate (1/time), applied implicitly: v /= 1 + h·damping
  double safety = 0;           // h <= safety / sqrt(λ̄); 0: kSafety2D or kSafety3D by dimension
  int max_substeps = 1 << 22;  // hard cap; reported when hit
};

struct Energy {
  double edges = 0;     // Σ kd (|e| − r_a − r_b)²
  double simplices = 0; // Σ kv (vol − vol*)²
  double kinetic = 0;   // Σ m |v|² / 2
  double elastic() const { return edges + simplices; }
  double total() const { return edges + simplices + kinetic; }
};

struct StepReport {
  int substeps = 0;
  double substep = 0;         // the sub-step length h
  bool capped = false;        // max_substeps was hit (h then exceeds the stability bound)
  bool lists_reused = false;  // the last step's per-incidence tables were reused (Connectivity::version)
};

// Preferred measure of a simplex whose edges have their rest lengths: Heron's formula in 2D,
// sqrt((r_a+r_b+r_c) r_a r_b r_c); Cayley–Menger in 3D.
double rest_area(double ra, double rb, double rc);
double rest_volume(const std::array<double, 6>& edge_lengths);  // edges 01 02 03 12 13 23

// Integrates the bodies over dt with velocity-Verlet (symplectic, kick-drift-kick) sub-steps
// and implicit damping:  v += h/2 F(x)/m;  x += h v;  v += h/2 F(x)/m;  v /= 1 + h·damping.
// F = −∇E + active force, the number of sub-steps chosen from a bound on the stiffest mode at
// the step's start and every few sub-steps (the geometry changes within a step).
//
// The last sub-step's closing half kick is left pending to the next step(), which takes it with
// the forces it computes anyway at its start: F once per sub-step, not once more at the step's
// end (between steps the mesh flips, cells grow, divide and collide, so the forces at the end
// would have to be computed again at the start). Between steps bodies.velocity therefore holds
// the velocity after the last drift, half a kick short; close() takes the pending half kick
// (one force evaluation), after which the velocity is synchronous with the positions and E + K
// has only an O((hω)²) bounded error, never a drift (damping only removes kinetic energy).
// Stepping on after close() gives the same bits as without it, when nothing changes between
// (the forces, radii, masses and stiffnesses close() sees are those the step would). The kick
// is one for every cell: velocities changed between steps (the sim's collision response, the
// cells its mesh stage puts back at rest) take it too. A Physics object integrates one set of
// bodies (the pending kick is theirs; forget() drops it) and keeps its scratch arrays between
// calls.
template <int Dim>
class Physics {
 public:
  StepReport step(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                  const Params& params, double dt);
  // Takes the last step's pending closing half kick and damping at the current positions, so
  // that bodies.velocity is synchronous with them (for energies and tests); nothing if none.
  void close(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, const Params& params);
  // Whether a closing half kick is pending (after a step() of at least one sub-step).
  bool pending() const { return pending_ > 0; }
  // Drops the pending half kick (for bodies whose velocities were set anew).
  void forget() { pending_ = 0; }
  // Elastic and kinetic energy of the current state (for stats and tests).
  static Energy energy(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                       const Params& params);
  // Adds −∇E to force (Dim arrays, one value per cell).
  static void add_elastic_forces(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                                 const Params& params, std::array<std::vector<double>, Dim>& force);
  // Upper bound on the largest eigenvalue of M^{-1/2} H M^{-1/2} (H the Hessian of E), the one
  // step() takes: the largest per-cell sum of the incident elements' Hessian eigenvalue bounds,
  // over the mass; in 3D the smaller of that and a block Gershgorin bound (see physics.cpp).
  // With `rows`, also the per-cell sums R_i (before the division by the mass); with `blocks` (3D),
  // the per-cell rows B_i of the block Gershgorin bound.
  static double stiffness_bound(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                                const Params& params, std::vector<double>* rows = nullptr,
                                std::vector<double>* blocks = nullptr);

  // Threads for the passes of step() (nullptr: serial; the same bits either way).
  ChunkRunner* runner = nullptr;

 private:
  struct CellUpdate {
    bool rows;     // also the stiffness bound's row sums
    double close;  // length of the sub-step to close (second half kick, damping), 0: none
    double damp;   // 1 / (1 + close·damping)
    double open;   // length of the sub-step to open (first half kick, drift), 0: none
  };
  Incidence incidence(const Connectivity<Dim>& connectivity, std::size_t cells);
  void element_pass(const Connectivity<Dim>& connectivity, const Params& params, bool rows);
  void cell_pass(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, const Incidence& incidence,
                 const Params& params, const CellUpdate& update);
  void open_pass(const Bodies<Dim>& bodies, double close, double damp, double open);
  bool same_lists(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity) const;
  void prepare(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, bool same_lists);
  void simplex_lists(const Connectivity<Dim>& connectivity, std::size_t cells);
  double bound(const Bodies<Dim>& bodies) const;

  std::array<std::vector<double>, Dim> force_;
  std::vector<double> x_, x_next_;  // the positions, cell-major (Dim values per cell); see step()
  std::vector<double> rest_;  // preferred measure of every simplex (radii are fixed in a step)
  // The preferred-measure cache, per Connectivity::simplex_keys key (else per position in the
  // list): each entry's measure and the corners' radii it was computed from.
  std::vector<double> rest_cache_, rest_radii_;
  bool rest_keyed_ = false;  // whether the cache is per key
  std::vector<double> row_;   // per-cell sums of the elements' largest Hessian eigenvalues
  std::vector<double> block_;  // 3D: per cell its row B_i of the block Gershgorin bound
  std::vector<double> inv_sqrt_mass_;  // 1 / sqrt(m_i)
  Incidence inc_;              // the step's incidence (see prepare())
  std::uint64_t last_version_ = 0;  // the last step()'s Connectivity::version (0: none)
  // The last sub-step's pending closing half kick: its length (0: none) and damping factor.
  double pending_ = 0, pending_damp_ = 1;
  // 2D: per triangle the factor of its force (see element_pass()) and its Hessian eigenvalue bound;
  // per edge incidence (Incidence::edges) the other cell.
  std::vector<double> simplex_scale_, simplex_row_;
  std::vector<std::int32_t> edge_other_;
  std::span<const std::int32_t> other_;  // Connectivity::edge_others, else edge_other_
  // 2D: per simplex incidence (Incidence::simplices) (b, c, s), the next two corners
  // counter-clockwise, the area gradient being ((y_b − y_c), (x_c − x_b)) / 2, and the triangle.
  // Listed once per step, so a sub-step reads no simplex.
  std::vector<std::array<std::int32_t, 3>> face_;
  // 3D: per chunk of kVisitChunkCells cells (the cell pass's chunks) the simplices with a corner
  // in it (increasing; simplex_lists()), for lists_cells_ cells (0: none); the counting sort's scratch.
  std::vector<std::int32_t> chunk_simplex_start_, chunk_simplices_;
  std::vector<std::uint32_t> list_counts_;
  std::size_t lists_cells_ = 0;
  // 3D rows: per cell whether it is coincident with a neighbour.
  std::vector<std::uint8_t> coincident_;
  // The incidence when the connectivity brings none.
  std::vector<std::int32_t> own_edge_start_, own_edges_, own_simplex_start_, own_simplices_;
};

extern template class Physics<2>;
extern template class Physics<3>;

}  // namespace sds::physics
