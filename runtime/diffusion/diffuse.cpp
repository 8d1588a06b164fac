// The implicit protein step: (diag(V(1+dt C)) + dt D W) p = V (p_old + dt s), solved by
// Jacobi-preconditioned conjugate gradients warm-started from p_old, on fixed row chunks;
// then the amount is restored exactly and the values clamped.
#include "diffusion/diffusion.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace sds::diffusion {
namespace {

// (A v)_i = V_i keep v_i + flux Σ_j w_ij (v_i − v_j) over the row's neighbours.
inline double apply_row(const Operator& op, int i, double keep, double flux, const double* v) {
  double sum = 0;
  const double vi = v[i];
  for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e) sum += op.weight[e] * (vi - v[op.neighbour[e]]);
  return op.volume[i] * keep * vi + flux * sum;
}

}  // namespace

void Diffuser::set_operator(Operator operator_in) { op_ = std::move(operator_in); }

StepReport Diffuser::step(std::span<double> p, std::span<const double> source, const Protein& protein,
                          double dt) {
  return step(op_, p, source, protein, dt);
}

StepReport Diffuser::step(const Operator& op, std::span<double> p, std::span<const double> source,
                          const Protein& protein, double dt, std::span<const double> guess) {
  assert(static_cast<int>(p.size()) == op.cells);
  assert(guess.empty() || guess.size() == p.size());
  const double* start = guess.empty() ? p.data() : guess.data();
  const auto n = static_cast<std::size_t>(op.cells);
  const double flux = dt * protein.diffusion;
  const double keep = 1 + dt * protein.decay;
  const std::size_t chunks = chunk_count(n);
  partial_.resize(chunks);
  // Sums the per-chunk partials in chunk order (the same bits for any thread count).
  auto total = [&](int k) {
    double s = 0;
    for (const auto& part : partial_) s += part[static_cast<std::size_t>(k)];
    return s;
  };
  // p[i] = value(i) clamped to [0, 1], in chunks; returns how many values were clamped.
  auto store_clamped = [&](auto&& value) {
    for_chunks(runner, chunks, [&](std::size_t c) {
      const ChunkRange rows = chunk_range(c, n);
      int clamped = 0;
      for (std::size_t i = rows.begin; i < rows.end; ++i) {
        const double v = value(i);
        const double kept = std::clamp(v, 0.0, 1.0);
        clamped += kept != v;
        p[i] = kept;
      }
      partial_[c][0] = clamped;
    });
    return static_cast<int>(total(0));
  };
  StepReport report;
  if (flux == 0) {
    // Nothing moves between cells: the system is diagonal, (1 + dt C) P_new = P_old + dt s,
    // and solved exactly cell by cell (no iteration; with C = 0 the amount is kept exactly).
    report.clamped_cells =
        store_clamped([&](std::size_t i) { return (p[i] + (source.empty() ? 0.0 : dt * source[i])) / keep; });
    report.bytes = static_cast<double>((source.empty() ? 16 : 24) * n);  // p in (+ source), p out
    return report;
  }
  for (auto* v : {&inverse_diagonal_, &rhs_, &x_, &r_, &d_, &q_}) v->resize(n);
  double* x = x_.data();
  double* r = r_.data();
  double* d = d_.data();
  double* q = q_.data();
  const double* inv = inverse_diagonal_.data();

  // Start: x = the guess (p_old if none), r = b − A x, d = M⁻¹ r; partials |b|², r·z.
  for_chunks(runner, chunks, [&](std::size_t c) {
    const ChunkRange rows = chunk_range(c, n);
    double bb = 0, rz = 0;
    for (std::size_t i = rows.begin; i < rows.end; ++i) {
      double wsum = 0;
      for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e) wsum += op.weight[e];
      inverse_diagonal_[i] = 1 / (op.volume[i] * keep + flux * wsum);
      rhs_[i] = op.volume[i] * (p[i] + (source.empty() ? 0.0 : dt * source[i]));
      x[i] = start[i];
      bb += rhs_[i] * rhs_[i];
    }
    for (std::size_t i = rows.begin; i < rows.end; ++i) {
      r[i] = rhs_[i] - apply_row(op, static_cast<int>(i), keep, flux, start);  // x = start (other chunks may not have copied theirs yet)
      d[i] = r[i] * inv[i];
      rz += r[i] * d[i];
    }
    partial_[c] = {bb, rz, 0};
  });
  const double bb = total(0);
  double rz = total(1);
  const double goal = tolerance * tolerance * bb;
  const int cap = max_iterations > 0 ? max_iterations : 4 * op.cells + 100;
  double rr = 0;
  for_chunks(runner, chunks, [&](std::size_t c) {
    const ChunkRange rows = chunk_range(c, n);
    double s = 0;
    for (std::size_t i = rows.begin; i < rows.end; ++i) s += r[i] * r[i];
    partial_[c][2] = s;
  });
  rr = total(2);
  while (bb > 0 && rr > goal && report.iterations < cap) {
    for_chunks(runner, chunks, [&](std::size_t c) {
      const ChunkRange rows = chunk_range(c, n);
      double dq = 0;
      for (std::size_t i = rows.begin; i < rows.end; ++i) {
        q[i] = apply_row(op, static_cast<int>(i), keep, flux, d);
        dq += d[i] * q[i];
      }
      partial_[c][0] = dq;
    });
    const double dq = total(0);
    if (!(dq > 0)) break;  // d = 0 (exact solution reached) or lost definiteness to rounding
    const double alpha = rz / dq;
    for_chunks(runner, chunks, [&](std::size_t c) {
      const ChunkRange rows = chunk_range(c, n);
      double rr_c = 0, rz_c = 0;
      for (std::size_t i = rows.begin; i < rows.end; ++i) {
        x[i] += alpha * d[i];
        r[i] -= alpha * q[i];
        rr_c += r[i] * r[i];
        rz_c += r[i] * r[i] * inv[i];
      }
      partial_[c][1] = rr_c;
      partial_[c][2] = rz_c;
    });
    ++report.iterations;
    rr = total(1);
    const double rz_next = total(2);
    if (rr <= goal) break;
    const double beta = rz_next / rz;
    rz = rz_next;
    for_chunks(runner, chunks, [&](std::size_t c) {
      const ChunkRange rows = chunk_range(c, n);
      for (std::size_t i = rows.begin; i < rows.end; ++i) d[i] = r[i] * inv[i] + beta * d[i];
    });
  }
  report.residual = bb > 0 ? std::sqrt(rr / bb) : 0.0;

  // The exact solution satisfies 1ᵀA p = (1 + dt C) Σ V p = Σ b (the columns of W sum to 0),
  // so the amount error is exactly the constant-mode part of the CG residual. Adding the
  // constant δ removes it: the amount balance then holds to rounding, whatever the tolerance.
  for_chunks(runner, chunks, [&](std::size_t c) {
    const ChunkRange rows = chunk_range(c, n);
    double target = 0, amount = 0, volume = 0;
    for (std::size_t i = rows.begin; i < rows.end; ++i) {
      target += rhs_[i];
      amount += keep * op.volume[i] * x[i];
      volume += keep * op.volume[i];
    }
    partial_[c] = {target, amount, volume};
  });
  const double target = total(0), amount = total(1), volume = total(2);
  const double delta = (target - amount) / volume;
  report.mass_fix = target != 0 ? std::abs(target - amount) / std::abs(target) : 0.0;
  report.clamped_cells = store_clamped([&](std::size_t i) { return x[i] + delta; });
  const double rows = static_cast<double>(n), entries = static_cast<double>(op.row_start[op.cells]);
  const double csr = 4 * rows + 12 * entries + 8 * rows;  // row_start, neighbour + weight, volume
  report.bytes = csr + ((source.empty() ? 8 : 16) + (guess.empty() ? 0 : 8)) * rows + 40 * rows  // start: p (+source, guess); inv, rhs, x, r, d
                 + 8 * rows                                          // |r|²
                 + report.iterations * (csr + 16 * rows              // q = A d: d in, q out
                                        + 56 * rows                  // x, r, d, q, inv in; x, r out
                                        + 32 * rows)                 // d = z + beta d
                 - (report.iterations > 0 && rr <= goal ? 32 * rows : 0)  // the last d update is skipped
                 + 24 * rows + 16 * rows;                            // amount fix; x in, p out
  return report;
}

}  // namespace sds::diffusion
