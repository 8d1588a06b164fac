"""Helpers for the stdlib outcome tests: run `sdsc run`, read back the frames it wrote.

A frame is read from the run's own .vtu (raw appended binary, UInt64 headers) into plain
Python lists; the tests measure the form from these, never from anything sdsc reports.
"""
import os, shutil, subprocess, sys, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "io"))
from check_outputs import read_vtu  # noqa: E402  (the io tests' reader of both encodings)


class Frame:
    """One .vtu frame: points (x, y, z), point arrays by name, simplices as index tuples."""

    def __init__(self, path):
        _, raw = read_vtu(path)
        arrays = {name: v for (section, name), v in raw.items() if section == "PointData"}
        pts = raw[("Points", "Points")]
        self.x, self.y, self.z = pts[0::3], pts[1::3], pts[2::3]
        self.n = len(self.x)
        conn, offs = raw[("Cells", "connectivity")], raw[("Cells", "offsets")]
        self.step = raw.get(("FieldData", "Step"), [0])[0]
        self.time = raw.get(("FieldData", "TimeValue"), [0.0])[0]
        self.arrays = arrays
        self.simplices, b = [], 0
        for e in offs:
            self.simplices.append(tuple(conn[b:e]))
            b = e

    def __getitem__(self, name):
        return self.arrays[name]

    def neighbours(self):
        """Adjacency lists from the simplices' edges."""
        adj = [set() for _ in range(self.n)]
        for s in self.simplices:
            for i in s:
                for j in s:
                    if i != j:
                        adj[i].add(j)
        return adj

    def components(self, mask):
        """Connected components (lists of point indices) of the cells where mask is true."""
        adj, seen, comps = self.neighbours(), [False] * self.n, []
        for s in range(self.n):
            if not mask[s] or seen[s]:
                continue
            comp, stack, seen[s] = [], [s], True
            while stack:
                i = stack.pop()
                comp.append(i)
                for j in adj[i]:
                    if mask[j] and not seen[j]:
                        seen[j] = True
                        stack.append(j)
            comps.append(comp)
        return comps

    def boundary(self):
        """Cells on the boundary: ends of edges that belong to one simplex only."""
        count = {}
        for s in self.simplices:
            for a in range(len(s)):
                e = tuple(sorted((s[a], s[(a + 1) % len(s)])))
                count[e] = count.get(e, 0) + 1
        on = [False] * self.n
        for (i, j), c in count.items():
            if c == 1:
                on[i] = on[j] = True
        return on


def run(sdsc, genome, out, *args):
    """`sdsc run genome --out out args...`; returns the final frame and the wall time."""
    if os.path.isdir(out):
        shutil.rmtree(out)
    t0 = time.time()
    r = subprocess.run([sdsc, "run", genome, "--out", out] + list(args), capture_output=True, text=True)
    wall = time.time() - t0
    if r.returncode != 0:
        sys.exit("FAIL: sdsc run %s %s exited %d\n%s%s" % (genome, " ".join(args), r.returncode, r.stdout, r.stderr))
    return last_frame(out), wall


def run_many(sdsc, genome, jobs, parallel=2):
    """Several `sdsc run`s, `parallel` at a time: jobs are (out, args) pairs. Returns each
    job's (final frame, wall time) in the jobs' order; exits with the first failure's output
    (kept in OUT.log). The runs are independent, so a set of seeds costs about half the time."""
    running, results = [], {}
    pending = list(enumerate(jobs))
    while pending or running:
        while pending and len(running) < parallel:
            k, (out, args) = pending.pop(0)
            if os.path.isdir(out):
                shutil.rmtree(out)
            os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
            log = open(out + ".log", "w")
            proc = subprocess.Popen([sdsc, "run", genome, "--out", out] + list(args), stdout=log, stderr=subprocess.STDOUT)
            running.append((k, out, args, proc, log, time.time()))
        time.sleep(0.1)
        for job in [j for j in running if j[3].poll() is not None]:
            k, out, args, proc, log, t0 = job
            running.remove(job)
            log.close()
            if proc.returncode != 0:
                for other in running:
                    other[3].kill()
                with open(out + ".log") as f:
                    sys.exit("FAIL: sdsc run %s %s exited %d\n%s" % (genome, " ".join(args), proc.returncode, f.read()))
            results[k] = (last_frame(out), time.time() - t0)
    return [results[k] for k in range(len(jobs))]


def last_frame(out):
    frames = sorted(f for f in os.listdir(os.path.join(out, "frames")) if f.endswith(".vtu"))
    return Frame(os.path.join(out, "frames", frames[-1]))


def check(cond, message):
    if not cond:
        sys.exit("FAIL: " + message)
    print("ok: " + message)


def fit_line(xs, ys):
    """Least-squares slope and intercept of ys against xs."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return slope, my - slope * mx
