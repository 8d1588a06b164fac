#!/usr/bin/env python3
"""std.phyllotaxis outcome: the mean divergence angle between successive primordia of
examples/phyllotaxis.genome is within 5 degrees of the golden angle (137.5), measured from
each run's own last .vtu frame, on every seed in SEEDS (the seed draws which ready ring cell
starts in which step: each seed is another trajectory of the same shoot, so no check hangs
on one chaotic run).

Which cells became primordia, and when, is read from the latching state `shoot.onset`
(the time a cell became a primordium, -1 for the meristem). A primordium is a connected
patch of such cells (through the run's own simplices' edges) whose onsets differ by at most
WINDOW time units from a neighbour's in the patch: a starting cell and the neighbours it
recruits, and two cells of one spot that started in the same step, are one primordium. Its
start is its earliest onset, its first cells those that started then; its azimuth about the
shoot axis (z) is that of the centroid of all its cells. Primordia are ordered by start;
divergence = the angle between successive azimuths folded into [0, 180]. The first SKIP
divergences (from the founder and the next primordium, near the pole) are left out of the
mean.

Checked always, on each seed: the founder is one primordium at time 0 on the +x side; every
primordium's first cells started in the generative ring (their z within the ring's band at
their onset, the ring's height read from the frames' field shoot.ring); primordia keep
starting as the ring rises (at least MIN_PRIMORDIA, in at least MIN_EVENTS separate
initiation events, the last after 70% of the run); they start one after another: successive
starts closer than WINDOW are at most MAX_CLOSE of them, each within LATENCY (the module's
Block stops every start for `refractory`, but reaches the rest of the shoot a step late);
the mean divergence is within 5 degrees of 137.5 (the issue's number). With --outcome also
(not yet met): no two starts closer than WINDOW, and a spiral rather than a mean of
alternating angles (at least two thirds of the divergences within 15 degrees of 137.5).
Usage: test_phyllotaxis.py SDSC OUT_DIR [--outcome]"""
import math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

GOLDEN = 180.0 * (3.0 - math.sqrt(5.0))  # 137.508 degrees
WINDOW = 1.0        # time units: neighbours starting this close together are one primordium
SKIP = 2
SEEDS = (1, 2, 3)   # the seed draws which ready cell starts when (std.phyllotaxis `chance`)
LATENCY = 0.25      # time units: two steps (dt = 0.1) and rounding
MAX_CLOSE = 0.25    # of the successive starts at most this fraction closer than WINDOW
MIN_PRIMORDIA = 12  # measured 17-19 over seeds 1-5
MIN_EVENTS = 10     # ... starting at separate times (the whole ring starting at once is one event)
BAND = 2 * 1.2      # examples/phyllotaxis.genome: initiation within 2 widths below the ring


def primordia(f, onset_name):
    """Primordia as dicts: start (time), cells, azimuth (degrees, of all its cells' centroid)
    and z (of its first cells)."""
    onset, adj = f[onset_name], f.neighbours()
    parent = {i: i for i in range(f.n) if onset[i] >= 0}

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in parent:
        for j in adj[i]:
            if j in parent and abs(onset[i] - onset[j]) <= WINDOW + 1e-9:
                parent[root(i)] = root(j)
    patches = {}
    for i in parent:
        patches.setdefault(root(i), []).append(i)
    groups = []
    for cells in patches.values():
        start = min(onset[i] for i in cells)
        first = [i for i in cells if onset[i] <= start + 1e-9]
        groups.append({"start": start, "cells": cells,
                       "azimuth": math.degrees(math.atan2(sum(f.y[i] for i in cells), sum(f.x[i] for i in cells))),
                       "z": sum(f.z[i] for i in first) / len(first)})
    return sorted(groups, key=lambda g: (g["start"], g["azimuth"]))


def divergence(a, b):
    return abs((b - a + 180.0) % 360.0 - 180.0)


def check_run(f, f0, tag, outcome):
    """The mechanism and the mean divergence (and with outcome, the spiral) on one run; returns the divergences."""
    ring0, ring1 = f0["field.shoot.ring"][0], f["field.shoot.ring"][0]
    rise = (ring1 - ring0) / (f.time - f0.time)
    groups = primordia(f, "shoot.onset")
    for k, g in enumerate(groups):
        d = divergence(groups[k - 1]["azimuth"], g["azimuth"]) if k else float("nan")
        print("%s primordium %2d: start %6.2f, %2d cells, z %6.2f (ring %6.2f), azimuth %7.1f, divergence %6.1f"
              % (tag, k, g["start"], len(g["cells"]), g["z"], ring0 + rise * g["start"], g["azimuth"], d))
    sdsrun.check(len(groups) > 0 and groups[0]["start"] == 0 and abs(groups[0]["azimuth"]) < 45,
                 "%s: the founder starts at time 0 on the +x side" % tag)
    sdsrun.check(len(groups) >= MIN_PRIMORDIA, "%s: %d primordia, at least %d" % (tag, len(groups), MIN_PRIMORDIA))
    off = max(max(g["z"] - (ring0 + rise * g["start"]), (ring0 + rise * g["start"] - BAND) - g["z"]) for g in groups)
    sdsrun.check(off <= 0.05, "%s: every primordium started in the generative ring (worst %.2f outside its band)"
                 % (tag, max(off, 0)))
    gaps = [b["start"] - a["start"] for a, b in zip(groups, groups[1:])]
    events = 1 + sum(1 for g in gaps if g > WINDOW)
    sdsrun.check(events >= MIN_EVENTS and groups[-1]["start"] > 0.7 * f.time,
                 "%s: primordia start in %d separate events up to time %.1f of %.1f (at least %d, the last after 70%%)"
                 % (tag, events, groups[-1]["start"], f.time, MIN_EVENTS))
    ds = [divergence(a["azimuth"], b["azimuth"]) for a, b in zip(groups, groups[1:])][SKIP:]
    mean = sum(ds) / len(ds)
    print("%s measured: mean divergence %.1f degrees over %d divergences %s (golden angle %.1f)"
          % (tag, mean, len(ds), [round(d, 1) for d in ds], GOLDEN))
    # Block stops every start for `refractory` after one, but it reaches the rest of the shoot a
    # step late (it is made in the step of the start and spreads in the next), so two starts can
    # fall in the same step or the next one; the per-step chance makes that rare.
    close = [g for g in gaps if g <= WINDOW]
    sdsrun.check(all(g <= LATENCY for g in close) and len(close) <= MAX_CLOSE * len(gaps),
                 "%s: primordia start one after another: %d of %d successive starts closer than %.0f time unit, "
                 "each within Block's one-step latency (%s; at most %.0f%%)"
                 % (tag, len(close), len(gaps), WINDOW, [round(g, 2) for g in close], 100 * MAX_CLOSE))
    sdsrun.check(abs(mean - GOLDEN) < 5, "%s: mean divergence %.1f degrees over %d divergences (golden angle %.1f)"
                 % (tag, mean, len(ds), GOLDEN))
    if outcome:
        sdsrun.check(not close, "%s: primordia start one at a time (%d pairs closer than %.0f)" % (tag, len(close), WINDOW))
        near = sum(1 for d in ds if abs(d - GOLDEN) < 15)
        sdsrun.check(3 * near >= 2 * len(ds), "%s: a golden-angle spiral, not a mean of alternating angles: %d of %d "
                     "divergences within 15 degrees of it (at least two thirds)" % (tag, near, len(ds)))
    return ds


def main():
    sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
    outcome = "--outcome" in sys.argv[3:]
    genome = os.path.join(HERE, "..", "..", "examples", "phyllotaxis.genome")
    jobs = [(os.path.join(out, "seed%d" % s), ["--seed", str(s), "--every", "100000", "--format", "vtu"]) for s in SEEDS]
    for s, (job, (f, wall)) in zip(SEEDS, zip(jobs, sdsrun.run_many(sdsc, genome, jobs))):
        f0 = sdsrun.Frame(os.path.join(job[0], "frames", "step_000000.vtu"))
        print("seed %d: %d cells, %d steps, %.1f s" % (s, f.n, f.step, wall))
        check_run(f, f0, "seed %d" % s, outcome)


if __name__ == "__main__":
    main()
