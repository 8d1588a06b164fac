import math, os, shutil, subprocess, sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tests", "io"))
from check_outputs import read_vtu  # noqa: E402

SDSC, WORK = sys.argv[1], sys.argv[2]
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
U = os.path.join(HERE, "embryo", "u.txt")


def run(name, text, *args, expect=0):
    g = os.path.join(WORK, name + ".genome")
    open(g, "w").write(text)
    out = os.path.join(WORK, name)
    p = subprocess.run([SDSC, "run", g, "--out", out, "--format", "vtu,csv", *args], capture_output=True, text=True,
                       timeout=600)
    if p.returncode != expect:
        sys.exit(f"FAIL: sdsc run {name} exited {p.returncode}, expected {expect}\n{p.stderr}")
    return out, p


def frames(out):
    pvd = ET.parse(os.path.join(out, "series.pvd")).getroot()
    return [os.path.join(out, d.get("file")) for d in pvd.iter("DataSet")]


def mesh_of(vtu):
    piece, arrays = read_vtu(vtu)
    n, m = int(piece["NumberOfPoints"]), int(piece["NumberOfCells"])
    pts, conn = arrays[("Points", "Points")], arrays[("Cells", "connectivity")]
    p = [(pts[3 * i], pts[3 * i + 1]) for i in range(n)]
    t = [tuple(conn[3 * j:3 * j + 3]) for j in range(m)]
    return p, t


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def min_angle(p, t):
    worst = 180.0
    for tri in t:
        for i in range(3):
            o, a, b = p[tri[i]], p[tri[(i + 1) % 3]], p[tri[(i + 2) % 3]]
            u, v = (a[0] - o[0], a[1] - o[1]), (b[0] - o[0], b[1] - o[1])
            worst = min(worst, math.degrees(math.atan2(abs(u[0] * v[1] - u[1] * v[0]), u[0] * v[0] + u[1] * v[1])))
    return worst


def inside_foreign(p, t):
    """Cells strictly inside a triangle that holds neither them nor a neighbour of theirs."""
    nb = [set() for _ in p]
    for a, b, c in t:
        nb[a] |= {b, c}
        nb[b] |= {a, c}
        nb[c] |= {a, b}
    count = 0
    for i, q in enumerate(p):
        near = nb[i] | {i}
        for a, b, c in t:
            if a in near or b in near or c in near:
                continue
            if cross(p[a], p[b], q) > 0 and cross(p[b], p[c], q) > 0 and cross(p[c], p[a], q) > 0:
                count += 1
                break
    return count


WORLD = "world { dimensions = 2; dt = 0.01; steps = 1; seed = 2; %s }\n"
shapes = {
    "disk": ("disk(radius = 10, cells = 500)", 500),
    "ellipse": ("ellipse(rx = 12, ry = 5, cells = 800)", 800),
    "rect": ("rect(width = 20, height = 6, cells = 300)", 300),
    "outline": ('mesh("%s", cells = 600)' % U, 600),
}
for name, (shape, cells) in shapes.items():
    out, _ = run(name, "gene idle { }\n" + WORLD % "" + "embryo { shape = %s; }\n" % shape, "--every", "1")
    first = frames(out)[0]
    p, t = mesh_of(first)
    assert abs(len(p) - cells) <= 0.1 * cells, f"{name}: {len(p)} cells, asked for {cells}"
    for tri in t:
        assert cross(p[tri[0]], p[tri[1]], p[tri[2]]) > 0, f"{name}: triangle {tri} not positive"
    a = min_angle(p, t)
    assert a >= 20, f"{name}: smallest angle {a:.1f} degrees"
    print(f"{name}: {len(p)} cells (asked {cells}), smallest angle {a:.1f}")

# A bad outline: file:line error, nothing run.
bad = os.path.join(HERE, "embryo", "bowtie.txt")
_, p = run("bad_outline", "gene idle { }\n" + WORLD % "" + 'embryo { shape = mesh("%s"); }\n' % bad, expect=3)
assert "bowtie.txt:" in p.stderr and "intersects itself" in p.stderr, p.stderr

# An embryo bigger than world.max_cells is refused before it is meshed (exit 3; meshing 10^9
# cells would take hours and the message would then give the built count).
_, p = run("too_many", "gene idle { }\n" + WORLD % "max_cells = 1000;" + "embryo { shape = disk(radius = 3000, cells = 1000000000); }\n",
           expect=3)
assert "1000000000 cells, more than world.max_cells = 1000" in p.stderr, p.stderr

# Two lobes pushed together: the arms of the U (y > 0.5) move toward x = 0.
PUSH = "gene push { when y > 0.5; move along (-x, 0) speed 3; }\n"
results = {}
for collisions in ("true", "false"):
    out, _ = run("u_" + collisions, PUSH + WORLD % ("collisions = %s;" % collisions) +
                 'embryo { shape = mesh("%s", cells = 260); }\n' % U, "--steps", "600", "--every", "100")
    results[collisions] = max(inside_foreign(*mesh_of(f)) for f in frames(out))
print("cells inside a foreign triangle: with collisions %d, without %d" % (results["true"], results["false"]))
assert results["true"] == 0, results
assert results["false"] > 0, "without collisions the arms should pass through each other: the test cannot fail"
print("ok")
