#!/usr/bin/env python3
"""std.limb outcome: examples/limb.genome, run on its defaults, grows a bud whose length along
the AER axis (x: the ridge starts at the +x pole) is at least twice its width (the larger of
its extents in y and z), measured from the run's own first and last .vtu frames; the embryo
starts as a sphere (length/width within 5% of 1), so the elongation is grown, and the ridge
(tissue aer) is at the distal end of the final bud.
Not yet reached: the example (1000 steps, ~15 s) ends at 1.82, 1.30-1.83 for nearby settings
(see docs/stdlib.md); registered in tests/stdlib/CMakeLists.txt but DISABLED until it is; run
it directly to measure.
Usage: test_limb.py SDSC OUT_DIR [--steps N]"""
import os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
extra = sys.argv[3:]
genome = os.path.join(HERE, "..", "..", "examples", "limb.genome")
last, wall = sdsrun.run(sdsc, genome, out, "--format", "vtu", *extra)
frames = sorted(f for f in os.listdir(os.path.join(out, "frames")) if f.endswith(".vtu"))
first = sdsrun.Frame(os.path.join(out, "frames", frames[0]))


def extents(f):
    return max(f.x) - min(f.x), max(max(f.y) - min(f.y), max(f.z) - min(f.z))


l0, w0 = extents(first)
sdsrun.check(abs(l0 / w0 - 1) < 0.05, "the embryo starts as a sphere (%.2f x %.2f)" % (l0, w0))
for name in frames:
    f = sdsrun.Frame(os.path.join(out, "frames", name))
    l, w = extents(f)
    print("step %d: %d cells, length %.2f, width %.2f, length/width %.2f" % (f.step, f.n, l, w, l / w))
length, width = extents(last)
aer = [i for i in range(last.n) if last["tissue"][i] == 2]   # tissues mesenchyme, epithelium, aer
sdsrun.check(aer and sum(last.x[i] for i in aer) / len(aer) > max(last.x) - 0.25 * length,
             "the ridge is at the distal end (%d aer cells)" % len(aer))
sdsrun.check(length >= 2 * width, "step %d: length %.2f >= 2 x width %.2f (ratio %.2f; %.0f s)" % (
    last.step, length, width, length / width, wall))
