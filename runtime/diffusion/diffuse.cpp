// The implicit protein step: assemble (diag(V(1+dt C)) + dt D W), solve by preconditioned
// conjugate gradients warm-started from the previous values, restore the amount, clamp.
#include "diffusion/diffusion.h"

#include <algorithm>
#include <cassert>
#include <utility>

namespace sds::diffusion {

void Diffuser::set_operator(Operator operator_in) {
  op_ = std::move(operator_in);
  const Operator& op = op_;
  const int n = op.cells;
  const int nnz = op.row_start[n] + n;
  matrix_.resize(n, n);
  matrix_.resizeNonZeros(nnz);
  int* outer = matrix_.outerIndexPtr();
  int* inner = matrix_.innerIndexPtr();
  diagonal_slot_.resize(n);
  int slot = 0;
  for (int i = 0; i < n; ++i) {
    outer[i] = slot;
    bool diagonal_done = false;
    for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e) {
      if (!diagonal_done && op.neighbour[e] > i) {
        diagonal_slot_[i] = slot;
        inner[slot++] = i;
        diagonal_done = true;
      }
      inner[slot++] = op.neighbour[e];
    }
    if (!diagonal_done) {
      diagonal_slot_[i] = slot;
      inner[slot++] = i;
    }
  }
  outer[n] = slot;
  rhs_.resize(n);
  guess_.resize(n);
  solution_.resize(n);
}

StepReport Diffuser::step(std::span<double> p, std::span<const double> source,
                          const Protein& protein, double dt) {
  assert(static_cast<int>(p.size()) == op_.cells);
  const Operator& op = op_;
  const int n = op.cells;
  const double flux = dt * protein.diffusion;
  const double keep = 1 + dt * protein.decay;
  double* value = matrix_.valuePtr();
  for (int i = 0; i < n; ++i) {
    int slot = matrix_.outerIndexPtr()[i];
    double diagonal = op.volume[i] * keep;
    for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e, ++slot) {
      if (slot == diagonal_slot_[i]) ++slot;
      value[slot] = -flux * op.weight[e];
      diagonal += flux * op.weight[e];
    }
    value[diagonal_slot_[i]] = diagonal;
    rhs_[i] = op.volume[i] * (p[i] + (source.empty() ? 0.0 : dt * source[i]));
    guess_[i] = p[i];
  }
  solver_.setTolerance(tolerance);
  solver_.setMaxIterations(max_iterations > 0 ? max_iterations : 4 * n + 100);
  solver_.compute(matrix_);
  solution_ = solver_.solveWithGuess(rhs_, guess_);

  StepReport report;
  report.iterations = static_cast<int>(solver_.iterations());
  report.residual = solver_.error();
  // The exact solution satisfies 1ᵀA p = (1 + dt C) Σ V p = Σ b (the columns of W sum to 0),
  // so the amount error is exactly the constant-mode part of the CG residual. Adding the
  // constant δ removes it: the amount balance then holds to rounding, whatever the tolerance.
  double target = 0, amount = 0, volume = 0;
  for (int i = 0; i < n; ++i) {
    target += rhs_[i];
    amount += keep * op.volume[i] * solution_[i];
    volume += keep * op.volume[i];
  }
  const double delta = (target - amount) / volume;
  report.mass_fix = target != 0 ? std::abs(target - amount) / std::abs(target) : 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = solution_[i] + delta;
    const double clamped = std::clamp(v, 0.0, 1.0);
    if (clamped != v) ++report.clamped_cells;
    p[i] = clamped;
  }
  return report;
}

}  // namespace sds::diffusion
