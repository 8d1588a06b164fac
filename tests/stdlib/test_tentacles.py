#!/usr/bin/env python3
"""std.tentacles outcome: examples/siphonophore.genome with arms = N grows exactly N tentacles,
for each setting of N in SETTINGS and on every seed in SEEDS (the seed draws the tentacle
cells' growth noise, so each seed is another trajectory of the same organism: the count
must not hang on one chaotic run).

Measured from each run's own last .vtu frame. The body's surface at the band is the median
distance from the axis (z) of the band's boundary body cells (z in [2, 3]); a tentacle is a
connected component (through the run's own simplices) of at least MIN_CELLS cells of tissue
`tentacle` (a budded patch has 5-11 cells; each budded cell divides up to twice) whose
outermost cell lies at least PROTRUSION (a cell diameter) beyond that surface. Other
tentacle-cell components (a few cells left inside the body) are few and small. The tentacles
sit round the band at its height, one in each of N directions 360/N degrees apart (the
N-fold pattern fitted to their azimuths; lobes bend, so within SLOT of the spacing).
Usage: test_tentacles.py SDSC OUT_DIR"""
import math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

SETTINGS = (4, 5)
SEEDS = (1, 2, 3)
STEPS = 600
PROTRUSION = 0.7   # beyond the band's body surface: about a cell diameter
MIN_CELLS = 20     # more than a budded patch
SLOT = 0.3         # each tentacle within 0.3 of the spacing of its direction (measured: up to 0.05 with
                   # std.tentacles' gather = 4, seeds 1-12; up to 0.17 without it, before d95cafd)


def measure(f, n):
    tentacle = [t == 1 for t in f["tissue"]]   # tissues body, tentacle: index 1
    on_boundary = f.boundary()
    rho = [math.hypot(f.x[i], f.y[i]) for i in range(f.n)]
    band = sorted(rho[i] for i in range(f.n) if not tentacle[i] and on_boundary[i] and 2 <= f.z[i] <= 3)
    surface = band[len(band) // 2]
    comps = f.components(tentacle)
    reach = [max(rho[i] for i in c) - surface for c in comps]
    arms = [(c, r) for c, r in zip(comps, reach) if r >= PROTRUSION and len(c) >= MIN_CELLS]
    rest = sum(len(c) for c in comps) - sum(len(c) for c, _ in arms)
    # Each tentacle's azimuth against the best-fitting N-fold pattern (its phase the circular
    # mean of N * azimuth): the offset from the nearest of the N directions, and which one.
    azimuth = [math.atan2(sum(f.y[i] for i in c), sum(f.x[i] for i in c)) for c, _ in arms]
    phase = math.atan2(sum(math.sin(n * a) for a in azimuth), sum(math.cos(n * a) for a in azimuth)) / n
    spacing = 2 * math.pi / n
    slot = [round((a - phase) / spacing) % n for a in azimuth]
    offset = [abs(math.degrees((a - phase + spacing / 2) % spacing - spacing / 2)) for a in azimuth]
    return {"surface": surface, "arms": arms, "rest": rest, "comps": comps, "reach": reach,
            "worst_offset": max(offset, default=180.0), "distinct": len(set(slot)) == len(slot),
            "z": [sum(f.z[i] for i in c) / len(c) for c, _ in arms]}


def main():
    sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
    genome = os.path.join(HERE, "..", "..", "examples", "siphonophore.genome")
    runs = [(n, s) for n in SETTINGS for s in SEEDS]
    jobs = [(os.path.join(out, "N%d-seed%d" % (n, s)),
             ["--set", "arms=%d" % n, "--seed", str(s), "--every", str(STEPS), "--format", "vtu"]) for n, s in runs]
    for (n, s), (f, wall) in zip(runs, sdsrun.run_many(sdsc, genome, jobs)):
        tag = "N=%d seed %d" % (n, s)
        sdsrun.check(f.step == STEPS, "%s: the run reached step %d (%d cells, %.1f s)" % (tag, STEPS, f.n, wall))
        m = measure(f, n)
        print("%s: body radius %.2f at the band; components (cells, reach beyond it): %s" % (
            tag, m["surface"], sorted(((len(c), round(r, 2)) for c, r in zip(m["comps"], m["reach"])), reverse=True)))
        arms = m["arms"]
        sdsrun.check(len(arms) == n, "%s: %d tentacles of >= %d cells protrude >= %.1f beyond the body (%d-%d cells, "
                     "reach %.2f-%.2f)" % (tag, len(arms), MIN_CELLS, PROTRUSION, min(len(c) for c, _ in arms),
                                           max(len(c) for c, _ in arms), min(r for _, r in arms), max(r for _, r in arms)))
        total = sum(len(c) for c, _ in arms)
        sdsrun.check(m["rest"] <= 0.1 * total, "%s: %d tentacle cells outside the tentacles (at most 10%%)" % (tag, m["rest"]))
        sdsrun.check(m["distinct"] and m["worst_offset"] < SLOT * 360 / n,
                     "%s: one tentacle in each of %d directions %.0f degrees apart (worst %.1f degrees off, at most %.0f)"
                     % (tag, n, 360 / n, m["worst_offset"], SLOT * 360 / n))
        sdsrun.check(all(1 <= z <= 4 for z in m["z"]), "%s: tentacles at the band (mean z %s)"
                     % (tag, [round(z, 2) for z in m["z"]]))


if __name__ == "__main__":
    main()
