// The implicit protein step: (diag(V(1+dt C)) + dt D W) p = V (p_old + dt s), solved by
// Jacobi-preconditioned conjugate gradients warm-started from p_old, on fixed row chunks;
// then the amount is restored exactly and the values clamped. Several proteins on the same
// operator are solved together, each pass reading the operator once for all of them.
#include "diffusion/diffusion.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <type_traits>
#include <utility>

namespace sds::diffusion {
namespace {

// out[k] = (A_k v_k)_i for the M jobs' vectors v[k]: V_i keep_k v_i + flux_k Σ_j w_ij (v_i − v_j)
// over row i's neighbours. The row is read once; each job's sum takes its terms in the row's
// order (a job alone gets the same bits).
template <int M>
inline void apply_rows(const Operator& op, std::size_t i, const double* const* v, const double* keep,
                       const double* flux, double* out) {
  double sum[M], vi[M];
  for (int k = 0; k < M; ++k) sum[k] = 0, vi[k] = v[k][i];
  for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e) {
    const double w = op.weight[e];
    const auto j = static_cast<std::size_t>(op.neighbour[e]);
    for (int k = 0; k < M; ++k) sum[k] += w * (vi[k] - v[k][j]);
  }
  for (int k = 0; k < M; ++k) out[k] = op.volume[i] * keep[k] * vi[k] + flux[k] * sum[k];
}

constexpr std::size_t kGroup = 4;  // jobs per joint pass

// Calls f(std::integral_constant<int, m>) for 1 <= m <= kGroup (the group's size at compile
// time, so that the per-row loops over the jobs unroll).
template <class F>
inline void with_size(std::size_t m, F&& f) {
  switch (m) {
    case 1: f(std::integral_constant<int, 1>{}); break;
    case 2: f(std::integral_constant<int, 2>{}); break;
    case 3: f(std::integral_constant<int, 3>{}); break;
    default: f(std::integral_constant<int, 4>{}); break;
  }
}

}  // namespace

void Diffuser::set_operator(Operator operator_in) { op_ = std::move(operator_in); }

StepReport Diffuser::step(std::span<double> p, std::span<const double> source, const Protein& protein,
                          double dt) {
  return step(op_, p, source, protein, dt);
}

StepReport Diffuser::step(const Operator& op, std::span<double> p, std::span<const double> source,
                          const Protein& protein, double dt, std::span<const double> guess) {
  const System system{p, source, protein, guess};
  StepReport report;
  step(op, std::span<const System>(&system, 1), dt, std::span<StepReport>(&report, 1));
  return report;
}

void Diffuser::step(const Operator& op, std::span<const System> systems, double dt, std::span<StepReport> reports) {
  assert(reports.size() == systems.size());
  const auto n = static_cast<std::size_t>(op.cells);
  const std::size_t chunks = chunk_count(n);
  const double rows = static_cast<double>(n), entries = static_cast<double>(op.row_start[op.cells]);
  const double csr = 4 * rows + 12 * entries + 8 * rows;  // row_start, neighbour + weight, volume
  // p[i] = value(i) clamped to [0, 1], in chunks; sets how many values were clamped and how
  // many are NaN (which the clamp keeps, and counts as clamped). Its per-chunk counts have
  // their own array: partial_ holds every job's sums side by side, and the jobs are stored one
  // after another from them.
  clamp_partial_.resize(chunks);
  auto store_clamped = [&](double* p, StepReport& report, auto&& value) {
    for_chunks(runner, chunks, [&](std::size_t c) {
      const ChunkRange range = chunk_range(c, n);
      int clamped = 0, nan = 0;
      for (std::size_t i = range.begin; i < range.end; ++i) {
        const double v = value(i);
        const double kept = std::clamp(v, 0.0, 1.0);
        clamped += kept != v;
        nan += kept != kept;
        p[i] = kept;
      }
      clamp_partial_[c] = {clamped, nan};
    });
    int s = 0, nan = 0;
    for (std::size_t c = 0; c < chunks; ++c) s += clamp_partial_[c][0], nan += clamp_partial_[c][1];
    report.clamped_cells = s;
    report.non_finite_cells = nan;
  };

  std::vector<Job>& jobs = jobs_;
  jobs.clear();
  if (work_.size() < systems.size()) work_.resize(systems.size());
  for (std::size_t k = 0; k < systems.size(); ++k) {
    const System& sys = systems[k];
    assert(static_cast<int>(sys.p.size()) == op.cells);
    assert(sys.guess.empty() || sys.guess.size() == sys.p.size());
    StepReport& report = reports[k];
    report = StepReport{};
    const double flux = dt * sys.protein.diffusion, keep = 1 + dt * sys.protein.decay;
    const double* source = sys.source.empty() ? nullptr : sys.source.data();
    if (flux == 0) {
      // Nothing moves between cells: the system is diagonal, (1 + dt C) P_new = P_old + dt s,
      // and solved exactly cell by cell (no iteration; with C = 0 the amount is kept exactly).
      double* p = sys.p.data();
      store_clamped(p, report, [&](std::size_t i) { return (p[i] + (source ? dt * source[i] : 0.0)) / keep; });
      report.bytes = static_cast<double>((source ? 24 : 16) * n);  // p in (+ source), p out
      continue;
    }
    Work& w = work_[k];
    for (auto* v : {&w.inverse_diagonal, &w.x, &w.r, &w.d, &w.q}) v->resize(n);
    Job job{k, flux, keep, sys.p.data(), source, sys.guess.empty() ? sys.p.data() : sys.guess.data(),
            w.inverse_diagonal.data(), w.x.data(), w.r.data(), w.d.data(), w.q.data()};
    jobs.push_back(job);
    report.bytes = (source ? 16 : 8) * rows + (sys.guess.empty() ? 0 : 8) * rows + 32 * rows  // start: p (+source, guess); inv, x, r, d
                   + 16 * rows + 16 * rows;  // amount fix (x, volume); x in, p out
  }
  if (jobs.empty()) return;
  partial_.resize(chunks * jobs.size());
  const std::size_t stride = jobs.size();
  auto part = [&](std::size_t chunk, std::size_t job) -> std::array<double, 4>& { return partial_[chunk * stride + job]; };
  // Sums job j's per-chunk partials in chunk order (the same bits for any thread count).
  auto total = [&](std::size_t job, int k) {
    double s = 0;
    for (std::size_t c = 0; c < chunks; ++c) s += part(c, job)[static_cast<std::size_t>(k)];
    return s;
  };
  std::vector<Job*>& active = active_;
  active.clear();
  // Runs body(chunk, group) over the row chunks for `active` in groups of at most kGroup jobs
  // (each group one pass over the rows), and charges `shared` bytes per pass, split evenly.
  auto joint_pass = [&](double shared, auto&& body) {
    for (std::size_t g = 0; g < active.size(); g += kGroup) {
      const std::span<Job* const> group(active.data() + g, std::min(kGroup, active.size() - g));
      for_chunks(runner, chunks, [&](std::size_t c) { body(c, group); });
      for (Job* j : group) reports[j->index].bytes += shared / static_cast<double>(group.size());
    }
  };
  for (Job& j : jobs) active.push_back(&j);
  auto slot = [&](const Job* j) { return static_cast<std::size_t>(j - jobs.data()); };

  // Start: x = the guess (p_old if none), r = b − A x, d = M⁻¹ r; partials |b|², r·z, |r|², Σ b
  // (b is used within the row: not stored).
  joint_pass(csr, [&](std::size_t c, std::span<Job* const> group) {
    with_size(group.size(), [&](auto size) {
      constexpr int M = decltype(size)::value;
      const ChunkRange range = chunk_range(c, n);
      double bb[M] = {}, rz[M] = {}, rr[M] = {}, sum_b[M] = {}, ax[M], keep[M], flux[M];
      const double* start[M];
      for (int k = 0; k < M; ++k) keep[k] = group[k]->keep, flux[k] = group[k]->flux, start[k] = group[k]->start;
      for (std::size_t i = range.begin; i < range.end; ++i) {
        double wsum = 0;
        for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e) wsum += op.weight[e];
        apply_rows<M>(op, i, start, keep, flux, ax);  // A x with x = start
        for (int k = 0; k < M; ++k) {
          Job& j = *group[k];
          j.inv[i] = 1 / (op.volume[i] * j.keep + j.flux * wsum);
          const double b = op.volume[i] * (j.p[i] + (j.source ? dt * j.source[i] : 0.0));
          j.x[i] = j.start[i];
          bb[k] += b * b;
          sum_b[k] += b;
          j.r[i] = b - ax[k];
          j.d[i] = j.r[i] * j.inv[i];
          rz[k] += j.r[i] * j.d[i];
          rr[k] += j.r[i] * j.r[i];
        }
      }
      for (int k = 0; k < M; ++k) part(c, slot(group[k])) = {bb[k], rz[k], rr[k], sum_b[k]};
    });
  });
  std::vector<Job*>& still = still_;
  auto keep_iterating = [&](auto&& keep) {
    still.clear();
    for (Job* j : active)
      if (keep(*j)) still.push_back(j);
    active.swap(still);
  };
  for (Job* j : active) {
    const std::size_t s = slot(j);
    j->bb = total(s, 0);
    j->rz = total(s, 1);
    j->rr = total(s, 2);
    j->goal = tolerance * tolerance * j->bb;
    j->target = total(s, 3);
  }
  const int cap = max_iterations > 0 ? max_iterations : 4 * op.cells + 100;
  keep_iterating([&](const Job& j) { return j.bb > 0 && j.rr > j.goal; });
  while (!active.empty()) {
    // q = A d, d·q.
    joint_pass(csr, [&](std::size_t c, std::span<Job* const> group) {
      with_size(group.size(), [&](auto size) {
        constexpr int M = decltype(size)::value;
        const ChunkRange range = chunk_range(c, n);
        double dq[M] = {}, ad[M], keep[M], flux[M];
        const double* d[M];
        double* q[M];
        for (int k = 0; k < M; ++k) keep[k] = group[k]->keep, flux[k] = group[k]->flux, d[k] = group[k]->d, q[k] = group[k]->q;
        for (std::size_t i = range.begin; i < range.end; ++i) {
          apply_rows<M>(op, i, d, keep, flux, ad);
          for (int k = 0; k < M; ++k) {
            q[k][i] = ad[k];
            dq[k] += d[k][i] * ad[k];
          }
        }
        for (int k = 0; k < M; ++k) part(c, slot(group[k]))[0] = dq[k];
      });
    });
    for (Job* j : active) reports[j->index].bytes += 16 * rows + 56 * rows;  // d in, q out; x, r, d, q, inv in, x, r out
    // d = 0 (exact solution reached) or lost definiteness to rounding: that job stops.
    keep_iterating([&](Job& j) {
      const double dq = total(slot(&j), 0);
      if (!(dq > 0)) {
        reports[j.index].bytes -= 56 * rows;  // no update pass
        return false;
      }
      j.alpha = j.rz / dq;
      return true;
    });
    if (active.empty()) break;
    joint_pass(0, [&](std::size_t c, std::span<Job* const> group) {
      const ChunkRange range = chunk_range(c, n);
      for (Job* jp : group) {
        Job& j = *jp;
        double rr_c = 0, rz_c = 0;
        for (std::size_t i = range.begin; i < range.end; ++i) {
          j.x[i] += j.alpha * j.d[i];
          j.r[i] -= j.alpha * j.q[i];
          rr_c += j.r[i] * j.r[i];
          rz_c += j.r[i] * j.r[i] * j.inv[i];
        }
        part(c, slot(jp))[1] = rr_c;
        part(c, slot(jp))[2] = rz_c;
      }
    });
    keep_iterating([&](Job& j) {
      StepReport& report = reports[j.index];
      ++report.iterations;
      j.rr = total(slot(&j), 1);
      const double rz_next = total(slot(&j), 2);
      if (j.rr <= j.goal || report.iterations >= cap) return false;  // done: no d update
      j.beta = rz_next / j.rz;
      j.rz = rz_next;
      report.bytes += 32 * rows;  // d = z + beta d
      return true;
    });
    joint_pass(0, [&](std::size_t c, std::span<Job* const> group) {
      const ChunkRange range = chunk_range(c, n);
      for (Job* jp : group) {
        Job& j = *jp;
        for (std::size_t i = range.begin; i < range.end; ++i) j.d[i] = j.r[i] * j.inv[i] + j.beta * j.d[i];
      }
    });
  }

  // The exact solution satisfies 1ᵀA p = (1 + dt C) Σ V p = Σ b (the columns of W sum to 0),
  // so the amount error is exactly the constant-mode part of the CG residual. Adding the
  // constant δ removes it: the amount balance then holds to rounding, whatever the tolerance.
  for (Job& j : jobs) active.push_back(&j);  // (active is empty here)
  joint_pass(0, [&](std::size_t c, std::span<Job* const> group) {
    const ChunkRange range = chunk_range(c, n);
    for (Job* jp : group) {
      const Job& j = *jp;
      double amount = 0, volume = 0;
      for (std::size_t i = range.begin; i < range.end; ++i) {
        amount += j.keep * op.volume[i] * j.x[i];
        volume += j.keep * op.volume[i];
      }
      part(c, slot(jp)) = {amount, volume, 0, 0};
    }
  });
  for (Job& j : jobs) {
    StepReport& report = reports[j.index];
    report.residual = j.bb > 0 ? std::sqrt(j.rr / j.bb) : 0.0;
    const std::size_t s = slot(&j);
    const double target = j.target, amount = total(s, 0), volume = total(s, 1);
    const double delta = (target - amount) / volume;
    report.mass_fix = target != 0 ? std::abs(target - amount) / std::abs(target) : 0.0;
    const double* x = j.x;
    store_clamped(j.p, report, [&](std::size_t i) { return x[i] + delta; });
  }
}

}  // namespace sds::diffusion
