import csv, os, re, shutil, subprocess, sys, time
import xml.etree.ElementTree as ET
from pathlib import Path

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tests", "io"))
sys.path.insert(0, os.path.join(ROOT, "tests", "surface"))
from check_outputs import read_vtu  # noqa: E402
from check_surface import read_ply, read_obj  # noqa: E402

SDSC, WORK = sys.argv[1], sys.argv[2]
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)


def run(genome, out, *args, expect=0):
    t0 = time.time()
    p = subprocess.run([SDSC, "run", genome, "--out", out, *args], capture_output=True, text=True, timeout=600)
    if p.returncode != expect:
        sys.exit(f"FAIL: sdsc run {genome} {' '.join(args)} exited {p.returncode}, expected {expect}\n{p.stderr}")
    print(f"  sdsc run {os.path.basename(genome)} {' '.join(args)}: {time.time() - t0:.1f} s", flush=True)
    return p


def det3(a, b, c):
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]))


def frames(out):
    pvd = ET.parse(os.path.join(out, "series.pvd")).getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    assert files, "series.pvd lists no frame"
    return files


def check_vtu(vtu, arrays_expected):
    piece, arrays = read_vtu(vtu)
    n, m = int(piece["NumberOfPoints"]), int(piece["NumberOfCells"])
    pts, conn = arrays[("Points", "Points")], arrays[("Cells", "connectivity")]
    assert m > 0 and len(conn) == 4 * m and set(arrays[("Cells", "types")]) == {10}, vtu
    p = [tuple(pts[3 * i:3 * i + 3]) for i in range(n)]
    used = set()
    for t in range(m):
        a, b, c, d = conn[4 * t:4 * t + 4]
        assert len({a, b, c, d}) == 4 and max(a, b, c, d) < n, (vtu, t)
        used.update((a, b, c, d))
        u = [p[b][k] - p[a][k] for k in range(3)]
        v = [p[c][k] - p[a][k] for k in range(3)]
        w = [p[d][k] - p[a][k] for k in range(3)]
        assert det3(u, v, w) > 0, f"{vtu}: tetrahedron {t} not positively oriented"
    assert len(used) == n, f"{vtu}: {n - len(used)} cells in no tetrahedron"
    # Every triangle in one or two tetrahedra (spec §6).
    faces = {}
    for t in range(m):
        q = conn[4 * t:4 * t + 4]
        for k in range(4):
            f = tuple(sorted(q[:k] + q[k + 1:]))
            faces[f] = faces.get(f, 0) + 1
    assert max(faces.values()) <= 2, f"{vtu}: a triangle in more than two tetrahedra"
    for name in arrays_expected:
        assert len(arrays[("PointData", name)]) == n, (vtu, name)
    return n, m, p, arrays


def check_closed_surface(name, points, faces):
    directed = set()
    for f in faces:
        assert len(f) == 3 and len(set(f)) == 3 and max(f) < len(points), (name, f)
        for k in range(3):
            e = (f[k], f[(k + 1) % 3])
            assert e not in directed, f"{name}: edge {e} twice in the same direction (not oriented/manifold)"
            directed.add(e)
    for a, b in directed:
        assert (b, a) in directed, f"{name}: edge {(a, b)} in one face only (not watertight)"
    edges = len(directed) // 2
    chi = len(points) - edges + len(faces)
    assert chi == 2, f"{name}: Euler characteristic {chi}, expected 2"
    # Outward orientation: the enclosed volume is positive.
    vol = sum(det3(points[a], points[b], points[c]) for a, b, c in faces) / 6
    assert vol > 0, f"{name}: enclosed volume {vol} (faces turned inward)"
    return vol


def state_hash(p):
    m = re.search(r"state hash ([0-9a-f]+)", p.stderr)
    assert m, p.stderr
    return m.group(1)


def final_values(out):
    return read_vtu(os.path.join(out, frames(out)[-1]))[1]


# 1. A small 3D organism: outputs in every format, valid tetrahedra, closed surfaces.
g = os.path.join(HERE, "run_3d", "grow3d.genome")
t1 = os.path.join(WORK, "t1")
p1 = run(g, t1, "--threads", "1", "--every", "10", "--format", "vtu,csv,ply,obj,png", "--color", "A")
files = frames(t1)
assert len(files) == 5, files  # steps 0, 10, 20, 30, 40
arrays = ["radius", "tissue", "generation", "age", "A", "born"] + ["gene." + x for x in
          ["source", "growth", "mitosis", "mitosis2", "apoptosis", "push", "mark", "tipping"]]
counts = []
for f in files:
    n, m, pts, arr = check_vtu(os.path.join(t1, f), arrays)
    assert all(0 <= v <= 1 for v in arr[("PointData", "A")]), f
    counts.append(n)
    stem = Path(t1) / f[:-4]
    ppts, colours, pfaces = read_ply(stem.with_suffix(".ply"))
    vol = check_closed_surface(str(stem) + ".ply", ppts, pfaces)
    assert len(set(colours)) > 1, f"{stem}.ply: one colour only (--color A has a gradient)"
    opts, _, ofaces = read_obj(stem.with_suffix(".obj"))
    check_closed_surface(str(stem) + ".obj", opts, ofaces)
    png = stem.with_suffix(".png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 1000, f"{stem}.png"
assert counts[-1] > counts[0] * 1.1, f"the organism did not grow: {counts}"
assert any(v == 1 for v in final_values(t1)[("PointData", "tissue")]), "no cell became tip"
rows = list(csv.DictReader(open(os.path.join(t1, "stats.csv"))))
assert len(rows) == len(files) and "total_A" in rows[0] and "elastic_energy" in rows[0], rows[0]
assert [int(float(r["cells"])) for r in rows] == counts, (rows, counts)
print("grow3d: VTU tetrahedra valid and positive, PLY/OBJ closed and oriented, PNG, stats ok; cells", counts)

# 2. Determinism: --threads 2 and the interpreter give the same organism.
p2 = run(g, os.path.join(WORK, "t2"), "--threads", "2", "--every", "10", "--format", "vtu,csv")
assert state_hash(p1) == state_hash(p2), "--threads 2 changed the result"
assert open(os.path.join(t1, "stats.csv")).read() == open(os.path.join(WORK, "t2", "stats.csv")).read()
run(g, os.path.join(WORK, "t3"), "--interpret", "--every", "10", "--format", "vtu")
a, b = final_values(t1), final_values(os.path.join(WORK, "t3"))
assert a.keys() == b.keys()
for key in a:
    assert len(a[key]) == len(b[key]), key
    for x, y in zip(a[key], b[key]):
        assert abs(x - y) <= 1e-9 * max(1.0, abs(x)), (key, x, y)
p4 = run(g, os.path.join(WORK, "t4"), "--seed", "4", "--every", "40", "--format", "csv")
assert state_hash(p4) != state_hash(p1), "--seed did not change the run"
print("grow3d: deterministic across threads, interpreter = JIT, seed matters")

# 3. Defaults and refusals: 3D writes vtu, csv, ply by default; svg is 2D only, ply/obj 3D only.
d = os.path.join(WORK, "default")
run(g, d, "--steps", "2", "--every", "1")
assert sorted(os.listdir(os.path.join(d, "frames"))) == sorted(
    f"step_{s:06d}.{e}" for s in range(3) for e in ("vtu", "ply")), os.listdir(os.path.join(d, "frames"))
assert os.path.exists(os.path.join(d, "stats.csv"))
p = run(g, os.path.join(WORK, "bad1"), "--format", "svg", expect=2)
assert "png" in p.stderr, p.stderr
p = run(os.path.join(HERE, "run", "grow.genome"), os.path.join(WORK, "bad2"), "--format", "ply", expect=2)
assert "3D" in p.stderr, p.stderr
print("formats: ok")

# 4. The limb bud (examples/limb.genome, issue 5): the organism, a sphere at first, grows out
# along x (towards the AER) into a bud longer than it is wide. The example runs 600 steps
# (~7 s); after 500 (913 cells) length/width is 2.90, so 1.1 has a wide margin (0.91 without
# growth: nothing pulls, the divisions push the tip out). tests/stdlib/test_limb.py measures
# the full run on five settings (2x, solid, ridge distal).
limb = os.path.join(ROOT, "examples", "limb.genome")
lo = os.path.join(WORK, "limb")
run(limb, lo, "--steps", "500", "--every", "500", "--format", "vtu")


def extent(vtu):
    pts = read_vtu(vtu)[1][("Points", "Points")]
    xs, ys, zs = pts[0::3], pts[1::3], pts[2::3]
    return max(xs) - min(xs), max(max(ys) - min(ys), max(zs) - min(zs)), xs


l0, w0, _ = extent(os.path.join(lo, frames(lo)[0]))
assert abs(l0 / w0 - 1) < 0.05, f"the limb embryo is not a sphere: {l0} x {w0}"
length, width, xs = extent(os.path.join(lo, frames(lo)[-1]))
print(f"limb: length {length:.3f} (x), width {width:.3f} (max of y, z), ratio {length / width:.3f}, cells {len(xs)}")
assert length > 1.1 * width, f"the limb bud is not longer than it is wide: {length:.3f} vs {width:.3f}"
print("run_3d: ok")
