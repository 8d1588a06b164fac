#!/usr/bin/env python3
"""Benchmark of `sdsc check` speed against genome size (a benchmark, not a test).

Generates genomes of 2,500 ... 80,000 lines with gen_genome.py, runs
`sdsc check` on each several times and takes the median wall time, then prints
a table and one JSON line:

  {"bench": "check", "results": [...], "linear_fit_r2": ..., "ms_per_kline": ...}

Times include process start-up; it is measured on a one-line genome and
reported as `startup_ms`, and `growth_ratio` compares the start-up-corrected
microseconds per line of the largest genome with the smallest (about 1 when
check time is linear in size). Any diagnostic from sdsc makes the benchmark fail.

usage: bench_check.py SDSC [--sizes 2500,5000,...] [--runs 5] [--workdir DIR]
"""
import argparse
import json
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


def run_check(sdsc: str, path: str) -> float:
    """One `sdsc check`; returns milliseconds. Fails loudly on any diagnostic."""
    t0 = time.perf_counter()
    p = subprocess.run([sdsc, "check", "--color=never", path], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    ms = (time.perf_counter() - t0) * 1000
    if p.returncode != 0 or p.stdout or p.stderr:
        sys.stderr.write(p.stdout.decode(errors="replace") + p.stderr.decode(errors="replace"))
        sys.exit(f"bench_check: `sdsc check {path}` exited {p.returncode} with diagnostics; "
                 "the generated genome must check cleanly")
    return ms


def median_ms(sdsc: str, path: str, runs: int) -> float:
    run_check(sdsc, path)  # warm-up: page cache, dynamic loader
    return statistics.median(run_check(sdsc, path) for _ in range(runs))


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
    ap.add_argument("--runs", type=int, default=5, help="timed runs per size (the median is reported)")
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
        startup = median_ms(a.sdsc, tiny, a.runs)

        results = []
        for n in sizes:
            path = os.path.join(work, f"check_{n}.genome")
            text = gen_genome.generate(n)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            lines = text.count("\n")
            ms = median_ms(a.sdsc, path, a.runs)
            results.append({"lines": lines, "bytes": len(text.encode()), "ms": round(ms, 2),
                            "us_per_line": round(ms * 1000 / lines, 3),
                            "net_us_per_line": round(max(ms - startup, 0) * 1000 / lines, 3)})

    xs = [r["lines"] for r in results]
    ys = [r["ms"] for r in results]
    _, slope, r2 = linear_fit(xs, ys)
    small, large = results[0], results[-1]
    growth = large["net_us_per_line"] / small["net_us_per_line"] if small["net_us_per_line"] > 0 else float("nan")
    at_20k = next((r["ms"] for r in results if r["lines"] == 20000), None)

    print(f"sdsc check: median of {a.runs} runs per size; start-up (one-line genome) {startup:.1f} ms")
    print(f"{'lines':>8} {'bytes':>10} {'ms':>10} {'us/line':>9} {'net us/line':>12}")
    for r in results:
        print(f"{r['lines']:>8} {r['bytes']:>10} {r['ms']:>10.2f} {r['us_per_line']:>9.2f} {r['net_us_per_line']:>12.2f}")
    print(f"linear fit: {slope * 1000:.2f} ms per 1000 lines, r^2 = {r2:.5f}; "
          f"net us/line {large['lines']} vs {small['lines']} lines: x{growth:.2f} "
          f"({'linear' if growth < 1.5 and r2 > 0.99 else 'NOT linear'})")
    if at_20k is not None:
        print(f"20,000 lines: {at_20k:.1f} ms")
    print(json.dumps({"bench": "check", "runs": a.runs, "startup_ms": round(startup, 2), "results": results,
                      "linear_fit_r2": round(r2, 5), "ms_per_kline": round(slope * 1000, 3),
                      "check_20k_ms": at_20k, "growth_ratio": round(growth, 3)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
