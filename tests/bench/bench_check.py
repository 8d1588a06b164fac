#!/usr/bin/env python3
"""Benchmark of `sdsc check` speed against genome size (a benchmark, not a test).

Generates genomes of 2,500 ... 80,000 lines with gen_genome.py, runs
`sdsc check` on each several times and takes the median wall time, then prints
a table and one JSON line:

  {"bench": "check", "results": [...], "linear_fit_r2": ..., "ms_per_kline": ...}

`ms` is wall time, `cpu_ms` the child's user+sys time (steadier on a busy
machine). Times include process start-up, measured on a one-line genome
(`startup_ms`); `growth_ratio` compares the start-up-corrected cpu microseconds
per line of the largest genome with the smallest (about 1 when check time is
linear in size) and `scaling_exponent` is k in cpu time ~ lines^k (1: linear,
2: quadratic). Any diagnostic from sdsc makes the benchmark fail.

usage: bench_check.py SDSC [--sizes 2500,5000,...] [--runs 5] [--workdir DIR]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import gen_genome  # noqa: E402

DEFAULT_SIZES = [2500, 5000, 10000, 20000, 40000, 80000]


def run_check(sdsc: str, path: str):
    """One `sdsc check`; returns (wall ms, cpu ms = user + sys of the child).
    Fails loudly on any diagnostic."""
    with tempfile.TemporaryFile() as out:
        t0 = time.perf_counter()
        p = subprocess.Popen([sdsc, "check", "--color=never", path], stdout=out, stderr=out)
        _, status, ru = os.wait4(p.pid, 0)
        wall = (time.perf_counter() - t0) * 1000
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        text = out.read().decode(errors="replace")
    if p.returncode != 0 or text:
        sys.stderr.write(text)
        sys.exit(f"bench_check: `sdsc check {path}` exited {p.returncode} with diagnostics; "
                 "the generated genome must check cleanly")
    return wall, (ru.ru_utime + ru.ru_stime) * 1000


def measure(sdsc: str, path: str, runs: int, budget_ms: float):
    """Median wall and cpu ms over at least `runs` runs (more for quick sizes,
    up to about `budget_ms` of total time, at most 25 runs)."""
    first, _ = run_check(sdsc, path)  # warm-up: page cache, dynamic loader
    n = max(runs, min(25, int(budget_ms / max(first, 1.0))))
    samples = [run_check(sdsc, path) for _ in range(n)]
    return statistics.median(w for w, _ in samples), statistics.median(c for _, c in samples), n


def linear_fit(xs, ys):
    """Least squares y = a + b x; returns (a, b, r2)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = sxy / sxx
    a = my - b * mx
    ss_res = sum((y - (a + b * x)) ** 2 for x, y in zip(xs, ys))
    ss_tot = sum((y - my) ** 2 for y in ys)
    return a, b, (1 - ss_res / ss_tot) if ss_tot > 0 else 1.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sdsc", help="path to the sdsc executable")
    ap.add_argument("--sizes", default=",".join(map(str, DEFAULT_SIZES)), help="comma-separated line counts")
    ap.add_argument("--runs", type=int, default=5, help="minimum timed runs per size (the median is reported)")
    ap.add_argument("--budget-ms", type=float, default=3000,
                    help="quick sizes get more runs, up to about this much time per size (at most 25)")
    ap.add_argument("--workdir", help="where to write the genomes (default: a temp dir, removed after)")
    a = ap.parse_args()
    sizes = [int(s) for s in a.sizes.split(",") if s]
    if len(sizes) < 2:
        sys.exit("bench_check: give at least two sizes")

    with tempfile.TemporaryDirectory(prefix="sds-bench-") as tmp:
        work = a.workdir or tmp
        os.makedirs(work, exist_ok=True)
        tiny = os.path.join(work, "startup.genome")
        with open(tiny, "w") as f:
            f.write("protein P { diffusion = 0; decay = 0; }\n")
        startup, startup_cpu, _ = measure(a.sdsc, tiny, a.runs, a.budget_ms)

        results = []
        for n in sizes:
            path = os.path.join(work, f"check_{n}.genome")
            text = gen_genome.generate(n)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            lines = text.count("\n")
            ms, cpu, runs = measure(a.sdsc, path, a.runs, a.budget_ms)
            results.append({"lines": lines, "bytes": len(text.encode()), "runs": runs, "ms": round(ms, 2),
                            "cpu_ms": round(cpu, 2), "us_per_line": round(ms * 1000 / lines, 3),
                            "net_cpu_us_per_line": round(max(cpu - startup_cpu, 0) * 1000 / lines, 3)})

    xs = [r["lines"] for r in results]
    _, slope, r2 = linear_fit(xs, [r["ms"] for r in results])
    _, cpu_slope, cpu_r2 = linear_fit(xs, [r["cpu_ms"] for r in results])
    small, large = results[0], results[-1]
    growth = (large["net_cpu_us_per_line"] / small["net_cpu_us_per_line"]
              if small["net_cpu_us_per_line"] > 0 else float("nan"))
    at_20k = next((r for r in results if r["lines"] == 20000), None)
    # t ~ lines^k from a log-log fit of the start-up-corrected cpu time: k = 1 is
    # linear, 2 quadratic. Unlike r^2 it is not dominated by the largest size.
    pts = [(math.log(r["lines"]), math.log(r["net_cpu_us_per_line"] * r["lines"]))
           for r in results if r["net_cpu_us_per_line"] > 0]
    k = linear_fit([x for x, _ in pts], [y for _, y in pts])[1] if len(pts) >= 2 else float("nan")
    linear = k < 1.15 and growth < 1.5

    print(f"sdsc check: median over >= {a.runs} runs per size; wall and cpu (user+sys) time")
    print(f"start-up (one-line genome): {startup:.1f} ms wall, {startup_cpu:.1f} ms cpu")
    print(f"{'lines':>8} {'bytes':>10} {'runs':>5} {'ms':>10} {'cpu ms':>10} {'us/line':>9} {'net cpu us/line':>16}")
    for r in results:
        print(f"{r['lines']:>8} {r['bytes']:>10} {r['runs']:>5} {r['ms']:>10.2f} {r['cpu_ms']:>10.2f} "
              f"{r['us_per_line']:>9.2f} {r['net_cpu_us_per_line']:>16.2f}")
    print(f"linear fit (wall): {slope * 1000:.2f} ms per 1000 lines, r^2 = {r2:.5f}; "
          f"(cpu): {cpu_slope * 1000:.2f} ms per 1000 lines, r^2 = {cpu_r2:.5f}")
    print(f"growth: net cpu us/line at {large['lines']} lines / at {small['lines']} lines = x{growth:.2f}"
          f"; time ~ lines^{k:.3f} -> {'linear' if linear else 'NOT linear'}")
    if at_20k:
        print(f"20,000 lines: {at_20k['ms']:.1f} ms wall, {at_20k['cpu_ms']:.1f} ms cpu")
    print(json.dumps({"bench": "check", "results": results,
                      "linear_fit_r2": round(r2, 5), "ms_per_kline": round(slope * 1000, 3),
                      "cpu_linear_fit_r2": round(cpu_r2, 5), "cpu_ms_per_kline": round(cpu_slope * 1000, 3),
                      "startup_ms": round(startup, 2), "startup_cpu_ms": round(startup_cpu, 2),
                      "check_20k_ms": at_20k["ms"] if at_20k else None,
                      "growth_ratio": round(growth, 3), "scaling_exponent": round(k, 3), "linear": linear}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
