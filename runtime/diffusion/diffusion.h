// Diffusion and decay of proteins between neighbouring cells (spec §5 step 2): a finite-volume
// Laplacian over the cells' dual regions, solved implicitly so any D >= 0 is stable.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/parallel.h"

namespace sds::diffusion {

// The discrete Laplacian of one geometry: symmetric non-negative edge weights w_ij in CSR
// (each edge stored in both rows, columns sorted) and the dual measure V_i of every cell, so
// (L P)_i = (1/V_i) Σ_j w_ij (P_j − P_i). Built once per step from positions and simplices.
struct Operator {
  int cells = 0;
  std::vector<std::int32_t> row_start;  // cells + 1 entries
  std::vector<std::int32_t> neighbour;  // row_start[cells] entries
  std::vector<double> weight;           // w_ij >= 0, same layout as neighbour
  std::vector<double> volume;           // V_i > 0 (dual area in 2D, dual volume in 3D)
  // Diagnostics of the weight builder: edges whose cotangent weight came out negative
  // (non-Delaunay interior edge, obtuse boundary angle) and were clamped to 0, and
  // degenerate simplices (zero area/volume) that contributed nothing.
  int clamped_edges = 0;
  int degenerate_simplices = 0;

  double total_volume() const;
  double amount(std::span<const double> p) const;  // Σ V_i P_i
};

// 2D: cotangent weights w_ij = (cot α + cot β)/2 summed over the (one or two) triangles of
// edge ij; V_i = mixed Voronoi area (Meyer et al. 2003: the Voronoi part of each incident
// non-obtuse triangle, half/quarter of an obtuse one), so Σ V_i is the mesh area.
// Negative edge weights are clamped to 0 (keeps the system an M-matrix: no new extrema, P
// stays in [0,1]); the mesh maintenance stage's Delaunay flips make that rare inside.
Operator build_operator_2d(std::span<const double> x, std::span<const double> y,
                           std::span<const std::array<std::int32_t, 3>> triangles);
// The same weights and measures for an operator whose CSR (cells, row_start, neighbour:
// sorted, symmetric, holding every edge of the triangles) is already set — the step keeps
// its neighbour CSR and only the geometry changes. One pass over the triangles, no
// allocation once op's arrays have their size.
// `entries` (optional, from index_triangles_2d for these triangles and this CSR) saves the
// search for each edge's two CSR entries.
void update_operator_2d(std::span<const double> x, std::span<const double> y,
                        std::span<const std::array<std::int32_t, 3>> triangles, Operator& op,
                        std::span<const std::array<std::int32_t, 6>> entries = {});
// The same on `runner`, in two passes of fixed chunks: per triangle its three half-cotangents
// and three dual-area shares into `scratch`, then per cell its row and measure summed over
// its triangles in increasing order — the serial update's terms in the serial order, so the
// result equals it bit for bit for any thread count. `triangle_start`/`cell_triangles` is
// each cell's incidence (cells + 1 offsets; entries 3·triangle + corner, increasing
// triangle within a cell), as sim::Adjacency has it; `places` from index_incidence_2d (read in
// the incidence's order: on the 10^5 rectangle, in one process, 9.2 -> 7.7 ms with 1 thread and
// 5.2 -> 4.4 ms with 2 against a table per triangle).
struct OperatorScratch2 {
  std::vector<std::array<double, 6>> triangle;  // 0.5·cot at corners 0..2, area share of corners 0..2
  std::vector<std::array<int, 3>> counts;       // per chunk: degenerate triangles, clamped row entries, V_i <= 0
};
void update_operator_2d(std::span<const double> x, std::span<const double> y,
                        std::span<const std::array<std::int32_t, 3>> triangles,
                        std::span<const std::int32_t> triangle_start, std::span<const std::int32_t> cell_triangles,
                        std::span<const std::array<std::int32_t, 2>> places, Operator& op,
                        OperatorScratch2& scratch, ChunkRunner* runner);
// For each triangle (corners k = 0, 1, 2, opposite edge (i, j) = (k+1, k+2)): the CSR
// positions of (i, j) and (j, i), as entries[t][2k] and entries[t][2k+1]. Valid while the
// triangles and the CSR are.
void index_triangles_2d(std::span<const std::array<std::int32_t, 3>> triangles, const Operator& op,
                        std::vector<std::array<std::int32_t, 6>>& entries);
// For each cell's incidence (as update_operator_2d on a runner takes it; cell i at corner a of
// triangle t): the CSR positions of (i, t[a+1]) and (i, t[a+2]), in row i — entries[t][2(a+2)] and
// entries[t][2(a+1)+1] of index_triangles_2d. In fixed chunks of cells on `runner`: per cell its
// row's positions in a table, then its triangles' two places from it (no search). Valid while the
// triangles, the incidence and the CSR are.
void index_incidence_2d(std::span<const std::array<std::int32_t, 3>> triangles,
                        std::span<const std::int32_t> triangle_start, std::span<const std::int32_t> cell_triangles,
                        const Operator& op, std::vector<std::array<std::int32_t, 2>>& places, ChunkRunner* runner);

// 3D: the P1 finite-element stiffness, w_ij = (1/6) Σ_tets l_kl cot θ_kl (θ_kl the dihedral
// angle at the opposite edge kl), computed as −(a_i·a_j)/(9 vol) from the face area vectors;
// V_i = a quarter of the volume of every incident tetrahedron. Negative weights clamped to 0.
// The CSR holds every edge of the tetrahedra (a degenerate one's edges too, weight 0 unless
// another tetrahedron gives them one). Equal, bit for bit, to update_operator_3d on that CSR.
Operator build_operator_3d(std::span<const double> x, std::span<const double> y,
                           std::span<const double> z,
                           std::span<const std::array<std::int32_t, 4>> tetrahedra);
// The 3D weights and measures in place, for an operator whose CSR (cells, row_start, neighbour:
// sorted, symmetric, holding every edge of the tetrahedra) is already set, as the step keeps
// its neighbour CSR while only the geometry changes. `tet_start`/`cell_tets` is each cell's
// incidence (cells + 1 offsets; entries 4·tet + corner, increasing tet within a cell), as
// Adjacency3 has it. Two passes, both in fixed chunks on `runner` (nullptr: inline): per
// tetrahedron its six weights and quarter volume into `scratch`, then per cell its row and
// measure summed over its tetrahedra in increasing order, so w_ij and w_ji are the same sum
// and the result is bit-identical for any thread count. No allocation once warm.
// `offsets` (optional, Adjacency3::tet_offsets): per incidence, where in the cell's row its
// tetrahedron's other three corners are (in increasing corner order), so that the row pass
// adds each term at its place without looking the column up (the same bits; on the 10^5 sphere,
// in one process, 34.8 -> 26.5 ms with 1 thread, 26.5 -> 20.3 ms with 2); used when it has
// cell_tets' size.
// `lists` (optional, with offsets): nonzero names these tetrahedra, this incidence, these offsets
// and this CSR (the same value must never be given for others; the step gives its Adjacency3
// version). From the second call with the same lists on, the row pass runs as chunks of
// kVisitChunkCells cells that each visit the tetrahedra with a corner in them (listed once per
// `lists`, increasing), compute their weights there and add them at the places of their corners
// in the chunk: no per-tetrahedron scratch written and gathered back (on the 10^5 sphere, in one
// process: 30.0 -> 25.6 ms with 1 thread, 15.2 -> 12.7 ms with 2; building the lists costs ~17 ms,
// hence not on a first call). The same terms in the same order: the same bits.
using RowOffsets = std::array<std::uint8_t, 4>;  // three places in a row (the fourth is padding)
struct OperatorScratch3 {
  std::vector<std::array<double, 7>> tet;  // six pair weights (01 02 03 12 13 23), vol/4 (0: degenerate)
  std::vector<std::array<int, 3>> counts;  // per chunk: degenerate tetrahedra, clamped row entries, V_i <= 0
  // The visits' lists for `lists` (0: none): per chunk the tetrahedra, per corner 4·t + k its
  // places (offsets by corner instead of by incidence), and the lists' counting scratch.
  std::uint64_t lists = 0, seen = 0;  // the lists built; the last `lists` given
  std::vector<std::int32_t> chunk_start, chunk_tets;
  std::vector<RowOffsets> corner_places;
  std::vector<std::uint32_t> list_counts;
};
// Per corner of a tetrahedron the other three in increasing order: the order of a RowOffsets'
// places, and of the row pass's terms.
inline constexpr int kOtherCorners[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
void update_operator_3d(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                        std::span<const std::array<std::int32_t, 4>> tetrahedra,
                        std::span<const std::int32_t> tet_start, std::span<const std::int32_t> cell_tets,
                        Operator& op, OperatorScratch3& scratch, ChunkRunner* runner = nullptr,
                        std::span<const RowOffsets> offsets = {}, std::uint64_t lists = 0);

struct Protein {
  double diffusion = 0;  // D_P, length²/time, >= 0
  double decay = 0;      // C_P, 1/time, >= 0
};

struct StepReport {
  int iterations = 0;       // conjugate-gradient iterations
  double residual = 0;      // relative residual |A p − b| / |b| at exit
  double mass_fix = 0;      // relative amount correction applied after the solve (see .cpp)
  int clamped_cells = 0;    // cells whose value was clamped to [0,1]
  int non_finite_cells = 0; // cells whose value is NaN (clamping leaves it; told in the same pass)
  // Memory traffic of the solve as implemented: every array each pass reads or writes, once
  // per pass (a chunk's neighbour gathers are taken as cache hits, writes counted once, as
  // STREAM counts them); for comparing the solver's bytes/s with the machine's bandwidth.
  double bytes = 0;
};

// One protein step of length dt, backward Euler in diffusion and decay, source explicit:
//   (diag(V (1 + dt C)) + dt D W) P_new = V (P_old + dt source),   then clamp to [0,1],
// W the weighted graph Laplacian of the operator. The matrix is symmetric positive
// definite and an M-matrix, so for source = 0 and P_old in [0,1], P_new is in [0,1] and
// (C = 0) Σ V P is conserved. Steady states are exact for any dt. source[i] is cell i's net
// rate Σ a_g (produce − consume), length cells (empty = no source).
// Solved by conjugate gradients with the Jacobi preconditioner (the matrix is diagonally
// dominant; for the usual dt D / h² << 1 a handful of iterations), warm-started from P_old
// (or the caller's guess),
// on fixed row chunks with per-chunk partial sums: bit-identical for any thread count.
// Without diffusion (D = 0) the matrix is diagonal and each cell is solved exactly, in one pass.
// A Diffuser keeps its vectors between calls: no allocation once warm.
class Diffuser {
 public:
  // Sets the geometry for the following steps (copied; pass an rvalue to avoid the copy).
  void set_operator(Operator op);
  const Operator& op() const { return op_; }
  // Advances p (length cells, read as the start-of-step values, updated in place).
  StepReport step(std::span<double> p, std::span<const double> source, const Protein& protein,
                  double dt);
  // The same with an operator the caller keeps (the step's, updated in place every step).
  // `guess` (optional, length cells) is the conjugate gradients' first iterate instead of
  // p_old, e.g. an extrapolation from the last steps: it changes only how many iterations the
  // solve takes to reach the tolerance, not what it solves.
  StepReport step(const Operator& op, std::span<double> p, std::span<const double> source,
                  const Protein& protein, double dt, std::span<const double> guess = {});

  // One protein's step in a joint solve (see step() for the fields).
  struct System {
    std::span<double> p;
    std::span<const double> source;
    Protein protein;
    std::span<const double> guess;
  };
  // Several proteins' steps on one operator, solved together: each pass over the rows reads
  // the operator once for every system still iterating. Each system's result, iteration count
  // and report are bit for bit what step() gives it alone (its own operations in its own
  // order); `bytes` counts the shared reads once, split between the systems sharing them.
  void step(const Operator& op, std::span<const System> systems, double dt, std::span<StepReport> reports);

  double tolerance = 1e-12;     // CG relative residual target |b − A p| / |b|
  int max_iterations = 0;       // 0: 4 * cells + 100
  ChunkRunner* runner = nullptr;  // threads for the row chunks (nullptr: the caller's)

 private:
  // One system's vectors (kept between calls: no allocation once warm).
  struct Work {
    std::vector<double> inverse_diagonal, x, r, d, q;
  };
  // A system's solve: its constants, pointers into its vectors, and CG state (target = Σ b,
  // the amount the solve must end with).
  struct Job {
    std::size_t index;  // in the caller's systems (and reports)
    double flux, keep;
    double* p;
    const double* source;  // nullptr: none
    const double* start;   // the first iterate: the guess, or p
    double *inv, *x, *r, *d, *q;
    double bb = 0, rz = 0, rr = 0, goal = 0, alpha = 0, beta = 0, target = 0;
  };
  Operator op_;
  std::vector<Work> work_;
  std::vector<Job> jobs_;  // this call's iterative systems; `active_`, `still_`: those iterating
  std::vector<Job*> active_, still_;
  std::vector<std::array<double, 4>> partial_;  // per system and row chunk
  std::vector<std::array<int, 2>> clamp_partial_;  // per row chunk: values clamped, NaN
};

}  // namespace sds::diffusion
