#!/usr/bin/env python3
"""std.turing outcome: the spot pattern's wavelength is within 20% of linear-stability
theory, for two parameter sets (wavelengths 4.7 and 3.3).

Theory (derivation in stdlib/std/turing.genome). With the Gierer-Meinhardt sources
  f = rho A^2 / H + sigma,  g = rho_h A^2   (decays mu, nu; diffusions Da, Dh)
the uniform steady state is A* = (rho nu / rho_h + sigma) / mu, H* = rho_h A*^2 / nu and
the sources' Jacobian there is S = [[2 rho A*/H*, -rho A*^2/H*^2], [2 rho_h A*, 0]].
The runtime's protein step is backward Euler in diffusion and decay with explicit
sources, (1 + dt (C + D l)) P_new = P_old + dt source, so a plane wave of wavenumber k
is multiplied each step by
  M(k) = diag(1 / (1 + dt (mu + Da l(k))), 1 / (1 + dt (nu + Dh l(k)))) (I + dt S)
where l(k) is the symbol of the mesh's discrete Laplacian: for the cotangent
(finite-volume) Laplacian of a triangular lattice of spacing h (edge weights 1/sqrt(3),
cell areas sqrt(3)/2 h^2)
  l(k) = 2 / (3 h^2) * sum_{j=0..5} (1 - cos(k h cos(theta - j pi / 3)))
(-> k^2 as k h -> 0), averaged over the direction theta. The fastest-growing k_max
maximises M(k)'s spectral radius; the predicted wavelength is 2 pi / k_max. h is the
mean edge length of the run's own mesh.

Measurement, from the last .vtu of `sdsc run examples/turing.genome`: the
direction-averaged structure factor S(k) = <|sum_i (A_i - mean A) exp(i k.x_i)|^2>
of the activator over the cell positions; the measured wavenumber is its peak.
Usage: test_turing.py SDSC OUT_DIR"""
import cmath, math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

DT = 0.05  # the example's world.dt


def lattice_symbol(k, h, directions=12):
    total = 0.0
    for d in range(directions):
        theta = math.pi * d / directions
        total += sum(1 - math.cos(k * h * math.cos(theta - j * math.pi / 3)) for j in range(6))
    return 2 / (3 * h * h) * total / directions


def step_growth(p, l):
    """Spectral radius of the one-step map M for a mode whose Laplacian symbol is l."""
    a = (p["rho"] * p["nu"] / p["rho_h"] + p["sigma"]) / p["mu"]
    hs = p["rho_h"] * a * a / p["nu"]
    s11, s12, s21, s22 = 2 * p["rho"] * a / hs, -p["rho"] * a * a / hs ** 2, 2 * p["rho_h"] * a, 0.0
    d1 = 1 / (1 + DT * (p["mu"] + p["Da"] * l))
    d2 = 1 / (1 + DT * (p["nu"] + p["Dh"] * l))
    m11, m12 = d1 * (1 + DT * s11), d1 * DT * s12
    m21, m22 = d2 * DT * s21, d2 * (1 + DT * s22)
    tr, det = m11 + m22, m11 * m22 - m12 * m21
    disc = tr * tr / 4 - det
    return abs(tr / 2) + math.sqrt(disc) if disc >= 0 else math.sqrt(det)


def fastest_k(p, symbol):
    ks = [0.005 * i for i in range(1, 1200)]
    return max(ks, key=lambda k: step_growth(p, symbol(k)))


def mean_edge(f):
    edges = set()
    for s in f.simplices:
        for a in range(3):
            edges.add(tuple(sorted((s[a], s[(a + 1) % 3]))))
    return sum(math.hypot(f.x[i] - f.x[j], f.y[i] - f.y[j]) for i, j in edges) / len(edges)


def structure_peak(f, values, kmax=4.0, dk=0.02, directions=24):
    m = sum(values) / len(values)
    dev = [v - m for v in values]
    best = (0.0, 0.0)
    for i in range(1, int(kmax / dk)):
        k, s = i * dk, 0.0
        for d in range(directions):
            c, sn = k * math.cos(math.pi * d / directions), k * math.sin(math.pi * d / directions)
            s += abs(sum(v * cmath.exp(1j * (c * x + sn * y)) for v, x, y in zip(dev, f.x, f.y))) ** 2
        best = max(best, (s / directions, k))
    return best[1]


sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
genome = os.path.join(HERE, "..", "..", "examples", "turing.genome")
base = dict(Da=0.15, Dh=4.5, mu=1, nu=2, rho=1, rho_h=22.2, sigma=0.01)
for name, p in (("defaults", base), ("short", dict(base, Da=0.075, Dh=2.25))):
    sets = []
    for key, v in p.items():  # every parameter set explicitly: the theory uses exactly these
        sets += ["--set", "%s=%g" % (key, v)]
    f, wall = sdsrun.run(sdsc, genome, os.path.join(out, name), "--every", "1200", "--format", "vtu", *sets)
    h = mean_edge(f)
    k_theory = fastest_k(p, lambda k: lattice_symbol(k, h))
    k_continuum = fastest_k(p, lambda k: k * k)
    k_seen = structure_peak(f, f["gm.Activator"])
    spots = len(f.components([v > 0.5 for v in f["gene.gm.spot"]]))
    print("%s: Da=%g Dh=%g, mesh spacing %.3f: k_max %.3f (continuum %.3f), measured %.3f; "
          "wavelength %.2f vs %.2f; %d spots; %.1f s" %
          (name, p["Da"], p["Dh"], h, k_theory, k_continuum, k_seen, 2 * math.pi / k_seen,
           2 * math.pi / k_theory, spots, wall))
    sdsrun.check(abs(k_seen - k_theory) <= 0.2 * k_theory,
                 "%s: measured wavenumber %.3f within 20%% of the fastest-growing %.3f (%+.1f%%)" %
                 (name, k_seen, k_theory, 100 * (k_seen / k_theory - 1)))
    sdsrun.check(spots >= 3, "%s: the activator formed spots (%d)" % (name, spots))
