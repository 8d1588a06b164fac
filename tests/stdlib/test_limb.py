#!/usr/bin/env python3
"""std.limb outcome: examples/limb.genome grows a bud whose length along the AER axis (x: the
ridge starts at the +x pole) is at least twice its width (the larger of its extents in y and
z), measured from each run's own first and last .vtu frames. Checked on the defaults and on
nearby settings (growth_rate 0.09 and 0.11, cells 280 and 330; the genome draws no random
numbers, so --seed changes nothing). On each run:
- the embryo starts as a sphere (length/width within 5% of 1), so the elongation is grown;
- length >= 2 x width, length being the whole organism's extent along x;
- the bud is solid over that length: the length counted only over 0.5-thick cross-sections
  (slabs across x) that hold at least 4 cells, going out from the embryo's centre both ways,
  is also >= 2 x width (a strand of single cells drawn out of the tip is not bud);
- the ridge (tissue aer) is at the distal end: its cells' mean x in the distal quarter.
A control proves the elongation comes from growth: the same genome with growth_rate 0 (the
progress zone still there and signalling, the ridge still following the tip) must stay below 1.5.
Measured on the surface-keeping embryos (the example runs 600 steps; whole / solid length over
width, ridge cells at mean x, tip): default 3.46 / 3.40 (21.01 x 6.07, 294 -> 1220 cells; 7 at
17.18, tip 17.64), growth_rate 0.09 3.31 / 3.30, 0.11 2.61 / 2.57, cells 280 3.39 / 3.30,
cells 330 3.58 / 3.49, the ridge in the distal quarter on each; control 0.91. 6 runs of 2-17 s
wall, two at a time, ~30 s wall and ~26 s CPU in all.
Usage: test_limb.py SDSC OUT_DIR"""
import os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
genome = os.path.join(HERE, "..", "..", "examples", "limb.genome")
SETTINGS = [("default", []), ("growth_rate=0.09", ["--set", "growth_rate=0.09"]),
            ("growth_rate=0.11", ["--set", "growth_rate=0.11"]), ("cells=280", ["--set", "cells=280"]),
            ("cells=330", ["--set", "cells=330"]), ("control growth_rate=0", ["--set", "growth_rate=0"])]
jobs = [(os.path.join(out, name.split()[-1].replace("=", "_")), args + ["--format", "vtu", "--every", "250"])
        for name, args in SETTINGS]
results = sdsrun.run_many(sdsc, genome, jobs)


def extents(f):
    return max(f.x) - min(f.x), max(max(f.y) - min(f.y), max(f.z) - min(f.z))


def solid_length(f, centre, slab=0.5, min_cells=4):
    """Extent along x of the slabs that hold >= min_cells cells, contiguous from the one
    containing the embryo's centre."""
    def count(a):
        return sum(1 for v in f.x if a <= v < a + slab)
    lo = centre - slab / 2
    while count(lo - slab) >= min_cells:
        lo -= slab
    hi = centre + slab / 2
    while count(hi) >= min_cells:
        hi += slab
    return min(hi, max(f.x)) - max(lo, min(f.x))


failures = []
for (name, _), (job_out, _), (last, wall) in zip(SETTINGS, jobs, results):
    frames = sorted(f for f in os.listdir(os.path.join(job_out, "frames")) if f.endswith(".vtu"))
    first = sdsrun.Frame(os.path.join(job_out, "frames", frames[0]))
    l0, w0 = extents(first)
    sdsrun.check(abs(l0 / w0 - 1) < 0.05, "%s: the embryo starts as a sphere (%.2f x %.2f)" % (name, l0, w0))
    centre = sum(first.x) / first.n
    length, width = extents(last)
    solid = solid_length(last, centre)
    aer = [i for i in range(last.n) if last["tissue"][i] == 2]   # tissues mesenchyme, epithelium, aer
    aer_x = sum(last.x[i] for i in aer) / len(aer) if aer else float("nan")
    print("%s: step %d, %d cells, length %.2f (solid %.2f), width %.2f, length/width %.2f (solid %.2f), "
          "ridge %d cells at mean x %.2f (tip %.2f), %.0f s" % (name, last.step, last.n, length, solid, width,
          length / width, solid / width, len(aer), aer_x, max(last.x), wall))
    if name.startswith("control"):
        sdsrun.check(length < 1.5 * width, "%s: without growth the bud stays short (%.2f < 1.5)" % (name, length / width))
        continue
    if length < 2 * width:
        failures.append("%s: length %.2f < 2 x width %.2f (%.2f)" % (name, length, width, length / width))
    if solid < 2 * width:
        failures.append("%s: solid length %.2f < 2 x width %.2f (%.2f)" % (name, solid, width, solid / width))
    if not (aer and aer_x > max(last.x) - 0.25 * length):
        failures.append("%s: the ridge is not at the distal end (mean x %.2f, tip %.2f, %d cells)" % (
            name, aer_x, max(last.x), len(aer)))
sdsrun.check(not failures, "every setting: length and solid length >= 2 x width, ridge distal" +
             "".join("\n  " + m for m in failures))
