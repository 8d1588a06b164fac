#!/usr/bin/env python3
"""std.gradient outcome: the steady-state decay length of a morphogen held at 1 on a
plane source is within 10% of sqrt(D/C), for two (D, C); the positional read-out
(std.gradient.locate) recovers the distance to the source.

Measured from the last .vtu of `sdsc run examples/gradient.genome`: ln(Morphogen)
against x over the cells with 0.02 < Morphogen < 0.8 (away from the source's own
cells and from the noise floor), least squares; lambda = -1 / slope.
Usage: test_gradient.py SDSC OUT_DIR"""
import math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sdsrun  # noqa: E402

sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
genome = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "gradient.genome")
SOURCE_END = -13  # the example's default source_end: cells with x < -13 hold the morphogen

for D, C in ((1.0, 0.25), (2.25, 0.25)):
    steps = int(round(5 / C / 0.02))  # 5/C time units at the example's dt: steady to ~1%
    f, wall = sdsrun.run(sdsc, genome, os.path.join(out, "D%g_C%g" % (D, C)), "--set", "D=%g" % D,
                         "--set", "C=%g" % C, "--steps", str(steps), "--every", str(steps), "--format", "vtu")
    m = f["Morphogen"]
    cells = [i for i in range(f.n) if 0.02 < m[i] < 0.8 and f.x[i] > SOURCE_END + 0.5]
    sdsrun.check(len(cells) >= 30, "D=%g C=%g: %d cells in the fitted range" % (D, C, len(cells)))
    slope, _ = sdsrun.fit_line([f.x[i] for i in cells], [math.log(m[i]) for i in cells])
    lam, theory = -1 / slope, math.sqrt(D / C)
    sdsrun.check(abs(lam - theory) <= 0.1 * theory,
                 "D=%g C=%g: decay length %.3f vs sqrt(D/C) = %.3f (%+.1f%%), %.1f s" %
                 (D, C, lam, theory, 100 * (lam / theory - 1), wall))
    # The read-out's distance against the real one, where the gradient is well resolved.
    d = f["ruler.distance"]
    # (0.5 is about a cell: where between the last held cell and the next the source ends.)
    near = [i for i in range(f.n) if 1 < f.x[i] - SOURCE_END < 3 * theory]
    worst = max(abs(d[i] - (f.x[i] - SOURCE_END)) - 0.1 * (f.x[i] - SOURCE_END) for i in near)
    sdsrun.check(worst < 0.5, "D=%g C=%g: locate's distance within 0.5 + 10%% of the true one over %d cells "
                 "(worst excess %.2f)" % (D, C, len(near), worst))
    # The threshold read-out is on exactly on the source side of P = 0.5.
    above = f["gene.anterior.above"]
    wrong = sum(1 for i in range(f.n) if (above[i] > 0.5) != (m[i] > 0.5) and abs(m[i] - 0.5) > 0.01)
    sdsrun.check(wrong == 0, "D=%g C=%g: anterior.above is on where Morphogen > 0.5 (%d cells disagree)" % (D, C, wrong))
