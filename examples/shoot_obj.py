#!/usr/bin/env python3
"""The shoot of examples/phyllotaxis.genome: a closed surface of revolution about z (OBJ).

Profile from the lower pole up: a quarter ellipse (height DOME, radius R), a cylinder of
height CYL, a cap of height CAP. The surface is rings of vertices about SPACING apart
(along the profile and round each ring); each vertex is moved at random along both (up to
0.15 of a spacing round, 0.3 along), so no ring of cells shares one height and the shoot's
generative ring does not meet a whole layer of cells at once. The shape is centred on the
origin. examples/shoot.obj is

    python3 examples/shoot_obj.py 3.5 9 40 2 0.75 1 examples/shoot.obj

Usage: shoot_obj.py R DOME CYL CAP SPACING SEED OUT"""
import math, random, sys


def profile(R, a, Lc, b, n=20000):
    """(z, r) samples from the lower pole to the upper one, and their arc lengths."""
    pts = []
    for i in range(n + 1):
        p = 0.5 * math.pi * i / n
        pts.append((a * (1 - math.cos(p)), R * math.sin(p)))
    for i in range(1, n + 1):
        pts.append((a + Lc * i / n, R))
    for i in range(1, n + 1):
        p = 0.5 * math.pi * i / n
        pts.append((a + Lc + b * math.sin(p), R * math.cos(p)))
    arc = [0.0]
    for (z0, r0), (z1, r1) in zip(pts, pts[1:]):
        arc.append(arc[-1] + math.hypot(z1 - z0, r1 - r0))
    return pts, arc


def at(pts, arc, t):
    """(z, r) at arc length t."""
    lo, hi = 0, len(arc) - 1
    while hi - lo > 1:
        m = (lo + hi) // 2
        if arc[m] <= t:
            lo = m
        else:
            hi = m
    f = (t - arc[lo]) / max(arc[hi] - arc[lo], 1e-12)
    return (pts[lo][0] + f * (pts[hi][0] - pts[lo][0]), pts[lo][1] + f * (pts[hi][1] - pts[lo][1]))


def main():
    R, a, Lc, b, s = (float(v) for v in sys.argv[1:6])
    seed, out = int(sys.argv[6]), sys.argv[7]
    rng = random.Random(seed)
    pts, arc = profile(R, a, Lc, b)
    total = arc[-1]
    nr = max(2, round(total / (s * math.sqrt(3) / 2)))
    step = total / nr
    H = a + Lc + b
    V, rings = [(0.0, 0.0, -H / 2)], []
    for k in range(1, nr):
        t = k * step + rng.uniform(-0.1, 0.1) * step
        z, r = at(pts, arc, t)
        n = max(5, round(2 * math.pi * r / s))
        off = rng.random()
        ring = []
        for j in range(n):
            th = 2 * math.pi * (j + off + rng.uniform(-0.15, 0.15)) / n
            zj, rj = at(pts, arc, min(max(t + rng.uniform(-0.3, 0.3) * step, 0.0), total))
            ring.append(len(V))
            V.append((rj * math.cos(th), rj * math.sin(th), zj - H / 2))
        rings.append(ring)
    V.append((0.0, 0.0, H / 2))
    top = len(V) - 1
    ang = lambda v: math.atan2(V[v][1], V[v][0]) % (2 * math.pi)  # noqa: E731
    F = [(0, rings[0][(j + 1) % len(rings[0])], rings[0][j]) for j in range(len(rings[0]))]
    for A, B in zip(rings, rings[1:]):
        # Zip two rings together in order of angle, from the vertex of each nearest angle 0.
        A = A[min(range(len(A)), key=lambda i: ang(A[i])):] + A[:min(range(len(A)), key=lambda i: ang(A[i]))]
        B = B[min(range(len(B)), key=lambda i: ang(B[i])):] + B[:min(range(len(B)), key=lambda i: ang(B[i]))]
        ua = [ang(v) for v in A] + [2 * math.pi + ang(A[0])]
        ub = [ang(v) for v in B] + [2 * math.pi + ang(B[0])]
        i = j = 0
        while i < len(A) or j < len(B):
            if j >= len(B) or (i < len(A) and ua[i + 1] <= ub[j + 1]):
                F.append((A[i], A[(i + 1) % len(A)], B[j % len(B)]))
                i += 1
            else:
                F.append((A[i % len(A)], B[(j + 1) % len(B)], B[j]))
                j += 1
    last = rings[-1]
    F += [(top, last[j], last[(j + 1) % len(last)]) for j in range(len(last))]
    with open(out, "w") as f:
        f.write("# shoot: R %g, lower dome %g, cylinder %g, cap %g, spacing %g, seed %d (%d vertices)\n"
                % (R, a, Lc, b, s, seed, len(V)))
        for v in V:
            f.write("v %.5f %.5f %.5f\n" % v)
        for t in F:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


main()
