#!/usr/bin/env python3
"""std.tentacles outcome: examples/siphonophore.genome with arms = N grows exactly N tentacles
for N = 5 and N = 8. A tentacle is a connected component (through the run's own simplices)
of at least 20 cells of tissue `tentacle` (a budded patch has 6-19; each budded cell
divides up to three times) that protrudes: its outermost cell lies at least half a cell
diameter (0.5) farther from the body's axis (z) than any body cell of the band (measured
tentacles reach 1-4). Other components (a few tentacle cells left inside the body) are
not tentacles, and are few and small. The tentacles sit round the band about 360/N degrees apart.
Usage: test_tentacles.py SDSC OUT_DIR"""
import math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

PROTRUSION = 0.5   # beyond the band's body surface: half a cell diameter
MIN_CELLS = 20    # more than a budded patch
sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
genome = os.path.join(HERE, "..", "..", "examples", "siphonophore.genome")
for n in (5, 8):
    f, wall = sdsrun.run(sdsc, genome, os.path.join(out, "N%d" % n), "--set", "arms=%d" % n,
                         "--every", "600", "--format", "vtu")
    sdsrun.check(f.step == 600, "N=%d: the run reached step 600 (%d cells, %.1f s)" % (n, f.n, wall))
    tentacle = [t == 1 for t in f["tissue"]]   # tissues body, tentacle: index 1
    rho = [math.hypot(f.x[i], f.y[i]) for i in range(f.n)]
    band = [rho[i] for i in range(f.n) if not tentacle[i] and 2 <= f.z[i] <= 3]
    surface = max(band)
    comps = f.components(tentacle)
    reach = [max(rho[i] for i in c) - surface for c in comps]
    arms = [c for c, r in zip(comps, reach) if r >= PROTRUSION and len(c) >= MIN_CELLS]
    print("N=%d: body radius %.2f at the band; components (cells, reach beyond it): %s" % (
        n, surface, sorted(((len(c), round(r, 2)) for c, r in zip(comps, reach)), reverse=True)))
    sdsrun.check(len(arms) == n, "N=%d: %d tentacles of >= %d cells protrude >= %.1f beyond the body" % (
        n, len(arms), MIN_CELLS, PROTRUSION))
    rest = sum(len(c) for c in comps) - sum(len(c) for c in arms)
    sdsrun.check(rest <= 0.1 * sum(len(c) for c in arms),
                 "N=%d: %d tentacle cells outside the tentacles (at most 10%%)" % (n, rest))
    centres = sorted(math.degrees(math.atan2(sum(f.y[i] for i in c), sum(f.x[i] for i in c))) % 360 for c in arms)
    gaps = [(b - a) % 360 for a, b in zip(centres, centres[1:] + centres[:1])]
    worst = max(abs(g - 360 / n) for g in gaps)
    sdsrun.check(worst < 0.25 * 360 / n, "N=%d: tentacles %.0f degrees apart (worst gap %.1f off)" % (n, 360 / n, worst))
    zs = [sum(f.z[i] for i in c) / len(c) for c in arms]
    sdsrun.check(all(1 <= z <= 4 for z in zs), "N=%d: tentacles at the band (mean z %s)" % (n, [round(z, 2) for z in zs]))
