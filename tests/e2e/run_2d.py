import csv, os, re, shutil, subprocess, sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tests", "io"))
from check_outputs import read_vtu  # noqa: E402

SDSC, WORK = sys.argv[1], sys.argv[2]
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)


def run(genome, out, *args, expect=0):
    p = subprocess.run([SDSC, "run", genome, "--out", out, *args], capture_output=True, text=True, timeout=600)
    if p.returncode != expect:
        sys.exit(f"FAIL: sdsc run {genome} {' '.join(args)} exited {p.returncode}, expected {expect}\n{p.stderr}")
    return p


def check_outputs(out, proteins, states, genes):
    pvd = ET.parse(os.path.join(out, "series.pvd")).getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    assert files, "series.pvd lists no frame"
    for f in files:
        vtu = os.path.join(out, f)
        piece, arrays = read_vtu(vtu)
        n, m = int(piece["NumberOfPoints"]), int(piece["NumberOfCells"])
        pts, conn = arrays[("Points", "Points")], arrays[("Cells", "connectivity")]
        assert len(conn) == 3 * m and set(arrays[("Cells", "types")]) == {5}
        for t in range(m):
            a, b, c = conn[3 * t:3 * t + 3]
            assert len({a, b, c}) == 3 and max(a, b, c) < n, (vtu, t)
            ax, ay, bx, by, cx, cy = pts[3 * a], pts[3 * a + 1], pts[3 * b], pts[3 * b + 1], pts[3 * c], pts[3 * c + 1]
            assert (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0, f"{vtu}: triangle {t} not positively oriented"
        for name in ["radius", "tissue"] + proteins + states + ["gene." + g for g in genes]:
            assert len(arrays[("PointData", name)]) == n, (vtu, name)
        for p in proteins:
            assert all(0 <= v <= 1 for v in arrays[("PointData", p)]), (vtu, p)
        svg = vtu[:-4] + ".svg"
        if os.path.exists(svg):
            root = ET.parse(svg).getroot()
            cells = [e for e in root.iter() if e.tag.endswith("path") and "cell" in (e.get("class") or "")]
            assert len(cells) >= n, (svg, len(cells), n)
    rows = list(csv.DictReader(open(os.path.join(out, "stats.csv"))))
    assert len(rows) == len(files), (len(rows), len(files))
    for p in proteins:
        assert "total_" + p in rows[0]
    return rows, files


def final_values(out):
    pvd = ET.parse(os.path.join(out, "series.pvd")).getroot()
    last = [d.get("file") for d in pvd.iter("DataSet")][-1]
    return read_vtu(os.path.join(out, last))[1]


def state_hash(p):
    m = re.search(r"state hash ([0-9a-f]+)", p.stderr)
    assert m, p.stderr
    return m.group(1)


# 1. every 2D example runs (briefly) and its outputs parse.
for name in sorted(os.listdir(os.path.join(ROOT, "examples"))):
    if not name.endswith(".genome"):
        continue
    g = os.path.join(ROOT, "examples", name)
    if "dimensions = 3" in open(g).read():
        continue
    out = os.path.join(WORK, name[:-7])
    run(g, out, "--steps", "60", "--every", "20")
    check_outputs(out, [], [], [])
    print("example ok:", name)

# 2. a growing organism: outputs, determinism across threads, interpreter = JIT.
g = os.path.join(HERE, "run", "grow.genome")
p1 = run(g, os.path.join(WORK, "t1"), "--threads", "1", "--every", "100")
rows, files = check_outputs(os.path.join(WORK, "t1"), ["A"], ["born"],
                            ["source", "growth", "mitosis", "mitosis2", "apoptosis", "mark"])
assert float(rows[-1]["cells"]) > float(rows[0]["cells"]), "the organism did not grow"
p2 = run(g, os.path.join(WORK, "t2"), "--threads", "2", "--every", "100")
assert state_hash(p1) == state_hash(p2), "--threads 2 changed the result"
assert open(os.path.join(WORK, "t1", "stats.csv")).read() == open(os.path.join(WORK, "t2", "stats.csv")).read()
p3 = run(g, os.path.join(WORK, "t3"), "--interpret", "--every", "100")
a, b = final_values(os.path.join(WORK, "t1")), final_values(os.path.join(WORK, "t3"))
assert a.keys() == b.keys()
for key in a:
    assert len(a[key]) == len(b[key]), key
    for x, y in zip(a[key], b[key]):
        assert abs(x - y) <= 1e-9 * max(1.0, abs(x)), (key, x, y)
p4 = run(g, os.path.join(WORK, "t4"), "--seed", "4", "--every", "100")
assert state_hash(p4) != state_hash(p1), "--seed did not change the run"
print("grow: deterministic across threads, interpreter = JIT, seed matters")

# 3. failures: max_cells -> exit 3 naming the step, frames kept; bad options -> exit 2.
out = os.path.join(WORK, "explode")
p = run(os.path.join(HERE, "run", "explode.genome"), out, "--every", "1", expect=3)
assert "max_cells" in p.stderr and "step" in p.stderr, p.stderr
check_outputs(out, [], [], ["always"])
run(g, os.path.join(WORK, "bad1"), "--set", "nope=1", expect=2)
run(g, os.path.join(WORK, "bad2"), "--format", "gif", expect=2)
run(g, os.path.join(WORK, "bad3"), "--set", "x", expect=2)
blocker = os.path.join(WORK, "file")
open(blocker, "w").write("not a directory")
p = run(g, blocker, expect=3)
assert "output" in p.stderr or "cannot" in p.stderr, p.stderr
print("failures: ok")

# 4. --set reaches the embryo's shape: segmentation's `cells` param sizes its rect.
seg = os.path.join(ROOT, "examples", "segmentation.genome")
def cells_after(out, *args):
    p = run(seg, os.path.join(WORK, out), "--steps", "1", "--format", "csv", *args)
    return int(re.search(r"(\d+) cells", p.stdout + p.stderr).group(1))
default, more = cells_after("seg_default"), cells_after("seg_more", "--set", "cells=2400")
assert abs(default - 600) <= 0.05 * 600 and abs(more - 2400) <= 0.05 * 2400, (default, more)
print(f"--set cells: {default} cells by default, {more} with cells=2400")

# 5. --seed reaches the embryo's random(): grow.genome sets `born = random()` on its boundary.
def embryo_born(out, *args):
    p = run(g, os.path.join(WORK, out), "--steps", "1", "--format", "vtu", *args)
    pvd = ET.parse(os.path.join(WORK, out, "series.pvd")).getroot()
    first = [d.get("file") for d in pvd.iter("DataSet")][0]
    born = read_vtu(os.path.join(WORK, out, first))[1][("PointData", "born")]
    return [b for b in born if b != 0]
a, a2, b = embryo_born("seed_a", "--seed", "11"), embryo_born("seed_a2", "--seed", "11"), embryo_born("seed_b", "--seed", "12")
assert len(a) > 20 and a == a2, (len(a), a[:3], a2[:3])
assert a != b, "--seed did not change the embryo's random() values"
print(f"--seed: the embryo's random() values follow the run's seed ({len(a)} boundary cells)")
print("run_2d: ok")
