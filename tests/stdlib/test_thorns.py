#!/usr/bin/env python3
"""std.thorns outcome: examples/thorns.genome grows one spike per activator spot, measured
from the run's own .vtu frames, for several seeds; a control whose thorns never start finds none.

Spots: at the frame where thorns start (time = onset), the connected components (through the
run's own tetrahedra) of surface cells (faces of one tetrahedron only) where the activator
is above 2 A* (gene spot). Thorns: at the last frame, the connected components of tissue
`thorn` whose outermost cell stands at least HEIGHT above the body's surface around it.
Promised and checked:
- one thorn per spot: as many thorns as spots, and at least MIN_SPOTS spots;
- each thorn sits at a spot: its cells include cells of exactly one spot (cell ids are stable:
  the run has no deaths, a division keeps the mother's id), and every spot has one thorn;
  seen from the centre, its tip is nearer that spot's centroid than any other spot's;
- spikes, not bumps: each thorn is taller than wide. Height: its tip's distance from the
  centre minus the body's radius under it (the median over the body's surface cells within
  BODY_ANGLE of the tip); width: its full width at half height, twice the largest reach from
  the thorn's axis (centre to tip: a cell's distance from it plus its radius) of its cells at
  least half its height above the body (a cone is half as wide there as at its base, a dome
  0.87 as wide);
- thorn cells outside the thorns (patches that did not rise) are at most a third of all thorn cells;
- control (--set onset=1000, 800 steps: thorns start after the run): spots form, no thorn grows.
Seeds 1 and 2 by default (seed 3 passes too: run it with `test_thorns.py SDSC OUT 1 2 3`).
Usage: test_thorns.py SDSC OUT_DIR [SEED...]"""
import math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

HEIGHT = 1.0       # a thorn stands out this far (about one and a half cell diameters)
MIN_SPOTS = 6
BODY_ANGLE = 40.0  # the body's surface cells within this angle of a thorn's tip give its local radius
THORN = 2          # tissue index: body, surface, thorn
sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
seeds = [int(s) for s in sys.argv[3:]] or [1, 2]
genome = os.path.join(HERE, "..", "..", "examples", "thorns.genome")


def surface(f):
    """Cells on a boundary face (a triangle of one tetrahedron only)."""
    count = {}
    for s in f.simplices:
        for a in range(4):
            face = tuple(sorted(s[:a] + s[a + 1:]))
            count[face] = count.get(face, 0) + 1
    on = [False] * f.n
    for face, c in count.items():
        if c == 1:
            for i in face:
                on[i] = True
    return on


def frame_at(run_dir, step):
    return sdsrun.Frame(os.path.join(run_dir, "frames", "step_%06d.vtu" % step))


def spots(f):
    on = surface(f)
    return f.components([on[i] and f["gene.th.rd.spot"][i] >= 0.5 for i in range(f.n)])


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def centroid_dir(f, cells):
    return unit([sum(f.x[i] for i in cells), sum(f.y[i] for i in cells), sum(f.z[i] for i in cells)])


def thorns(f):
    """The thorn-tissue components that stand out, each as (cells, height, width, tip direction),
    and the number of thorn cells in components that do not."""
    on = surface(f)
    r = [math.sqrt(f.x[i] ** 2 + f.y[i] ** 2 + f.z[i] ** 2) for i in range(f.n)]
    body = [i for i in range(f.n) if on[i] and f["tissue"][i] != THORN]
    found, rest = [], 0
    for c in f.components([t == THORN for t in f["tissue"]]):
        tip = max(c, key=lambda i: r[i])
        u = [f.x[tip] / r[tip], f.y[tip] / r[tip], f.z[tip] / r[tip]]
        # The body's radius under the thorn: the median over its surface cells within BODY_ANGLE.
        near = sorted(r[i] for i in body
                      if f.x[i] * u[0] + f.y[i] * u[1] + f.z[i] * u[2] >= r[i] * math.cos(math.radians(BODY_ANGLE)))
        body_r = near[len(near) // 2]
        height = r[tip] - body_r
        if height < HEIGHT:
            rest += len(c)
            continue
        lateral = 0.0
        for i in c:
            if r[i] - body_r >= height / 2:
                along = f.x[i] * u[0] + f.y[i] * u[1] + f.z[i] * u[2]
                lateral = max(lateral, math.sqrt(max(r[i] ** 2 - along ** 2, 0.0)) + f["radius"][i])
        found.append((c, height, 2 * lateral, u))
    return found, rest


def angle(u, v):
    return math.degrees(math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(u, v))))))


def onset_step(run_dir):
    """The first frame at or after time = onset (the example's onset and dt, from its frames)."""
    names = sorted(n for n in os.listdir(os.path.join(run_dir, "frames")) if n.endswith(".vtu"))
    for n in names:
        f = sdsrun.Frame(os.path.join(run_dir, "frames", n))
        if f.time >= ONSET - 1e-9:
            return f
    sys.exit("FAIL: no frame at time %g" % ONSET)


ONSET = 12  # examples/thorns.genome's onset (time)
for seed in seeds:
    run_dir = os.path.join(out, "seed%d" % seed)
    last, wall = sdsrun.run(sdsc, genome, run_dir, "--seed", str(seed), "--every", "100", "--format", "vtu")
    start = onset_step(run_dir)
    sp = spots(start)
    th, rest = thorns(last)
    print("seed %d: %d -> %d cells in %.1f s; %d spots of %s surface cells at step %d" % (
        seed, start.n, last.n, wall, len(sp), sorted(len(s) for s in sp), start.step))
    print("  thorns (cells, height, width): %s; %d thorn cells elsewhere" % (
        sorted((len(c), round(h, 2), round(w, 2)) for c, h, w, _ in th), rest))
    sdsrun.check(len(sp) >= MIN_SPOTS, "seed %d: %d activator spots on the surface (>= %d)" % (seed, len(sp), MIN_SPOTS))
    sdsrun.check(len(th) == len(sp), "seed %d: %d thorns standing >= %.1f out for %d spots" % (
        seed, len(th), HEIGHT, len(sp)))
    spot_of = {}
    for k, s in enumerate(sp):
        for i in s:
            spot_of[i] = k
    claimed = []
    for c, h, w, u in th:
        hit = sorted({spot_of[i] for i in c if i in spot_of})
        sdsrun.check(len(hit) == 1, "seed %d: a thorn (%d cells) grew from exactly one spot (%s)" % (seed, len(c), hit))
        a = [angle(u, centroid_dir(start, s)) for s in sp]
        sdsrun.check(min(range(len(sp)), key=lambda k: a[k]) == hit[0],
                     "seed %d: its tip points at that spot (%.1f degrees from its centre, the next spot %.1f)" % (
                         seed, a[hit[0]], min(x for k, x in enumerate(a) if k != hit[0])))
        sdsrun.check(h > w, "seed %d: it is taller than wide (height %.2f, width %.2f)" % (seed, h, w))
        claimed.append(hit[0])
    sdsrun.check(sorted(claimed) == list(range(len(sp))), "seed %d: every spot has its own thorn" % seed)
    total = rest + sum(len(c) for c, _, _, _ in th)
    sdsrun.check(rest <= total / 3, "seed %d: %d of %d thorn cells outside the thorns (at most a third)" % (
        seed, rest, total))

control = os.path.join(out, "control")
last, wall = sdsrun.run(sdsc, genome, control, "--set", "onset=1000", "--steps", "800", "--every", "800", "--format", "vtu")
sp = spots(last)
th, _ = thorns(last)
sdsrun.check(len(sp) >= MIN_SPOTS and not th and THORN not in last["tissue"],
             "control (onset after the run): %d spots, %d thorns, no thorn cells (%.1f s)" % (len(sp), len(th), wall))
