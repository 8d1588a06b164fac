#!/usr/bin/env python3
"""std.symmetry outcome: examples/symmetry.genome with petals = N gives exactly N separate
organs (connected components, through the run's own simplices, of the cells whose
flower.organ gene is on) for N = 5 and N = 8, equally spaced round the centre (successive
organ centroids 360/N degrees apart, within 5 degrees), of similar size; the field
flower.angle agrees with atan2 to 1e-9.
Usage: test_symmetry.py SDSC OUT_DIR"""
import math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
genome = os.path.join(HERE, "..", "..", "examples", "symmetry.genome")
for n in (5, 8):
    f, wall = sdsrun.run(sdsc, genome, os.path.join(out, "N%d" % n), "--set", "petals=%d" % n,
                         "--every", "1000", "--format", "vtu")
    angle = f["field.flower.angle"]
    err = max(abs(angle[i] - math.atan2(f.y[i], f.x[i])) for i in range(f.n) if math.hypot(f.x[i], f.y[i]) > 1e-6)
    sdsrun.check(err < 1e-9, "N=%d: the polar angle field matches atan2 (largest difference %.1e)" % (n, err))
    organs = f.components([g > 0.5 for g in f["gene.flower.organ"]])
    sdsrun.check(len(organs) == n, "N=%d: %d organs (%.1f s)" % (n, len(organs), wall))
    sizes = sorted(len(c) for c in organs)
    sdsrun.check(sizes[0] >= 0.7 * sizes[-1], "N=%d: organs of similar size %s" % (n, sizes))
    centres = sorted(math.degrees(math.atan2(sum(f.y[i] for i in c), sum(f.x[i] for i in c))) % 360 for c in organs)
    gaps = [(b - a) % 360 for a, b in zip(centres, centres[1:] + centres[:1])]
    worst = max(abs(g - 360 / n) for g in gaps)
    sdsrun.check(worst < 5, "N=%d: organs %.0f degrees apart (worst gap %.1f off)" % (n, 360 / n, worst))
