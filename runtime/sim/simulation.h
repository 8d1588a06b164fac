// One organism developing under one genome: the step as a fixed sequence of
// named stages (spec §5): kernel -> proteins -> growth -> actions -> physics ->
// mesh. Deterministic for a given seed whatever the thread count: the parallel
// parts (kernel ranges, the diffusion solver's row chunks) split the work into
// chunks fixed by the problem size, never by the thread count, and reduce in
// chunk order. The step allocates nothing once warm: the connectivity is
// rebuilt in one linear pass into arrays that keep their capacity.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "abi/sds_kernel.h"
#include "collision/collision.h"
#include "collision/collision3d.h"  // --- 3D ---
#include "diffusion/diffusion.h"
#include "physics/physics.h"
#include "sim/adjacency.h"
#include "sim/adjacency3d.h"  // --- 3D ---
#include "sim/organism.h"
#include "sim/thread_pool.h"
#include "topology3d/topology3d.h"  // --- 3D ---

namespace sds {

namespace topo2d {
struct Division;  // --- 3D --- (divide_3d returns the 2D result type: ok, fore, aft)
}

// What the runtime needs of a genome: plain data, no compiler type.
struct GenomeSpec {
  struct Protein {
    std::string name;
    double diffusion = 0, decay = 0;
  };
  int dimensions = 2;
  double dt = 0.01;
  uint64_t seed = 1;
  double spring = 10, volume = 5, damping = 0.5;
  bool collisions = true;
  int64_t max_cells = 1000000;
  // Whether the kernel reads the cell built-in `volume` (false: the kernel stage does not
  // compute it, and SdsCells::volume holds zeros).
  bool reads_volume = true;
  std::vector<Protein> proteins;
  std::vector<std::string> tissues, states, genes, fields;
  std::vector<double> params;
  // The compiled kernel (JIT) or the reference interpreter behind the same
  // signature; must be callable from several threads on disjoint ranges.
  std::function<void(const SdsCells*, const SdsGlobals*, const SdsOutputs*, int64_t, int64_t)> kernel;
};

// Why a run stopped early (spec §7, exit 3).
struct SimError {
  std::string stage;    // "kernel", "proteins", ...
  int64_t step = 0;
  uint64_t cell = 0;    // cell id, when one cell is to blame
  bool has_cell = false;
  std::string message;
};

struct StageTimes {
  static constexpr int kStages = 6;
  static constexpr std::array<const char*, kStages> names = {"kernel", "proteins", "growth", "actions", "physics", "mesh"};
  std::array<double, kStages> seconds{};
};

class Simulation {
 public:
  Simulation(GenomeSpec genome, Organism organism, int threads = 1);

  // Advances one step; false (with error()) when the run must stop.
  bool step();
  const SimError& error() const { return error_; }

  int64_t steps_done() const { return step_; }
  double time() const { return time_; }
  const Organism& organism() const { return org_; }
  // Mutable access: the caller may change the complex, so the step's connectivity is
  // rebuilt before it is used again (read through a const Simulation to avoid that).
  Organism& organism() {
    topology_changed_ = true;
    return org_;
  }
  const GenomeSpec& genome() const { return genome_; }
  const StageTimes& times() const { return times_; }
  // The diffusion solver's share of the proteins stage, summed over the steps.
  struct DiffusionStats {
    double seconds = 0;  // in the conjugate-gradient solves (operator update excluded)
    double update_seconds = 0;  // rebuilding the operator's weights and measures
    double bytes = 0;    // the solves' memory traffic (diffusion::StepReport::bytes)
    int64_t solves = 0, iterations = 0;
    // Solves that stopped (iteration cap, lost definiteness) above kUnconverged relative
    // residual: their values are less accurate than the spec's step (the amount is still
    // balanced exactly by the solver's constant-mode fix).
    static constexpr double kUnconverged = 1e-6;
    int64_t unconverged = 0;
    double worst_residual = 0;
  };
  const DiffusionStats& diffusion_stats() const { return diffusion_stats_; }
  // The protein solver, for its settings (tolerance, iteration cap).
  diffusion::Diffuser& diffuser() { return diffuser_; }
  // Physics sub-steps summed over the steps (the stiffness bound decides how many).
  int64_t physics_substeps() const { return physics_substeps_; }
  // Rebuilds of the step's compact connectivity (after divisions, deaths or mesh flips).
  int64_t connectivity_rebuilds() const { return static_cast<int64_t>(adjacency_version_ + adjacency3_version_); }
  // Physics stages that reused the last one's per-incidence tables (no topology change between).
  int64_t physics_lists_reused() const { return physics_lists_reused_; }
  // Actions done and refused, summed over the steps. A division or death is refused when the
  // topology operation could not keep every invariant of the complex (the cell stays as it
  // was; if its genes still ask, it tries again next step).
  struct ActionCounts {
    int64_t divisions = 0, deaths = 0;
    int64_t refused_divisions = 0, refused_deaths = 0;
    int64_t first_refused_step = -1;  // the first refusal: step and cell id
    uint64_t first_refused_cell = 0;
  };
  const ActionCounts& action_counts() const { return action_counts_; }
  // The mesh stage's last resort: when physics inverted simplices that flips could not repair,
  // their corners went back to their positions from before the physics stage (velocities
  // zeroed), so those cells did not move that step. Counted over the run.
  struct PositionRestores {
    int64_t steps = 0;           // steps in which some cell was put back
    int64_t cells = 0;           // cells put back, summed over those steps (each cell once a step)
    int64_t first_step = -1;     // the first: step and one of its cells' id
    uint64_t first_cell = 0;
  };
  const PositionRestores& position_restores() const { return position_restores_; }
  // Last computed field values per cell slot ([field][slot]).
  const std::vector<std::vector<double>>& fields() const { return field_; }

  // Σ_i V_i P_i for protein p (V_i: the cell's dual-region measure).
  double protein_amount(size_t p) const;
  double mean_radius() const;
  double elastic_energy() const;
  // Dual-region measure of every cell slot (barycentric share of incident simplices).
  std::vector<double> cell_volumes() const;
  // A hash of the whole state (positions, radii, every per-cell array, the
  // topology), for determinism tests.
  uint64_t state_hash() const;

 private:
  bool stage_kernel();
  bool stage_proteins();
  bool stage_growth();
  bool stage_actions();
  bool stage_physics();
  bool stage_mesh();
  bool fail(const char* stage, const std::string& msg, int64_t cell_slot = -1);
  void refused(int64_t& counter, CellId cell);  // counts a refused action, keeps the first
  // Rebuilds adj_ (the compact cells, triangles, edges, neighbour CSR) from the complex.
  void rebuild_adjacency();
  // Barycentric dual measure of every cell slot into out (no allocation once warm).
  // Per cell slot its share of its simplices' measures (`shares`: per simplex slot, scratch).
  void accumulate_cell_volumes(std::vector<double>& out, std::vector<double>& shares) const;

  std::unique_ptr<ThreadPool> pool_;
  Adjacency adj_;
  // Set by every topological operation of the step (division, death, flips): the
  // adjacency must be rebuilt before it is used again.
  bool topology_changed_ = true;
  uint64_t adjacency_version_ = 0;  // 2D: counts rebuild_adjacency() calls
  uint64_t kernel_adjacency_ = ~uint64_t(0);  // the version the kernel's neighbour lists were built from
  diffusion::Operator operator_;
  std::vector<std::array<int32_t, 2>> incidence_places_;  // each cell's triangles' two edges in operator_
  diffusion::OperatorScratch2 operator_scratch_;
  // 2D: the boundary cells (slots, increasing) as the last rebuild_adjacency() found them;
  // current until a division or death (flips keep the boundary cells).
  std::vector<CellIndex> boundary_slots_;
  bool boundary_current_ = false;
  // Each protein's value at the start of the last step's protein stage, per cell slot, and
  // the id of the cell that held the slot then (kNoId: none): the solver's first iterate
  // is the linear extrapolation 2 P − P_last for a cell that was there, P otherwise.
  std::vector<std::vector<double>> protein_last_;
  std::vector<CellId> protein_last_id_;
  std::vector<std::uint8_t> collision_tested_;  // 3D: per compact cell, tested for collisions
  static constexpr CellId kNoId = ~CellId(0);
  std::vector<double> before_physics_;  // positions (dim per slot; 2D: live slots) before the physics stage
  // Compact (live-cell) scratch arrays for the diffusion and physics libraries.
  std::vector<double> cx_, cy_, cvx_, cvy_, cmass_, cradius_, cfx_, cfy_;
  // Per protein its compact values, rates and first iterate for the joint protein solve.
  std::vector<std::vector<double>> cvalue_, crate_, cguess_;
  std::vector<diffusion::Diffuser::System> systems_;
  std::vector<diffusion::StepReport> system_reports_;
  std::vector<std::size_t> system_protein_;  // the protein of each of systems_
  std::vector<std::pair<CellId, CellIndex>> acting_;  // cells that die or divide, by id
  collision::Detector collider_;
  diffusion::Diffuser diffuser_;
  physics::Physics<2> physics2_;

  GenomeSpec genome_;
  Organism org_;
  int threads_;
  int64_t step_ = 0;
  double time_ = 0;
  SimError error_;
  StageTimes times_;
  ActionCounts action_counts_;
  PositionRestores position_restores_;
  std::vector<CellIndex> restored_;  // the mesh stage's restored cells (cleared as it starts)
  topo3d::TetScan tet_scan_;         // the 3D mesh stage's scan of the tetrahedra after physics
  void count_restores();             // sorts and dedups restored_, adds it to position_restores_
  DiffusionStats diffusion_stats_;
  int64_t physics_substeps_ = 0;
  int64_t physics_lists_reused_ = 0;

  // Kernel inputs (snapshots) and outputs, sized to the cell slots.
  std::vector<double> x_, y_, z_, volume_, radius_;
  std::vector<double> simplex_share_;  // per simplex slot, accumulate_cell_volumes()' scratch
  std::vector<uint8_t> boundary_;
  std::vector<uint64_t> ids_;
  std::vector<int32_t> nbr_begin_, nbr_index_;
  std::vector<std::vector<double>> gene_out_, rate_, field_, state_val_, protein_val_;
  std::vector<std::vector<uint8_t>> state_set_, protein_set_;
  std::vector<double> growth_, move_[3], divdir_[3];
  std::vector<uint8_t> die_, divide_;
  std::vector<int32_t> become_;
  std::vector<const double*> in_protein_, in_state_, in_gene_;
  std::vector<double*> out_gene_, out_rate_, out_field_, out_state_, out_protein_;
  std::vector<uint8_t*> out_state_set_, out_protein_set_;

  // --- 3D --- (runtime/sim/step3d.cpp: the tetrahedral bodies of the dimension-specific
  // stages; adj_ holds the compact cells, neighbour CSR, edges and boundary flags in 3D too)
  void rebuild_adjacency_3d();
  void update_operator_3d();  // the proteins stage's P1 operator on the step's tetrahedra
  topo2d::Division divide_3d(CellIndex c);
  bool kill_3d(CellIndex c);
  bool stage_physics_3d();
  bool stage_mesh_3d();
  double elastic_energy_3d() const;
  Adjacency3 adj3_;
  collision::Detector3 collider3_;
  physics::Physics<3> physics3_;
  std::vector<double> cz_, cvz_, cfz_;
  std::vector<SimplexIndex> bad_tets_;
  diffusion::OperatorScratch3 operator3_scratch_;  // update_operator_3d's per-tetrahedron weights
  std::vector<uint8_t> chunk_flags_;                // per chunk: stage_mesh_3d, an inverted tetrahedron; stage_proteins, a non-finite rate
  uint64_t adjacency3_version_ = 0;                 // rebuilds of adj3_ (collision's Mesh3::topology)
  // --- end 3D ---
};

}  // namespace sds
