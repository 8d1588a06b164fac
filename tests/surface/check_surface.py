#!/usr/bin/env python3
"""Reads back the sample surface outputs with a reader of our own (and, with --blender, with
Blender's PLY importer) and checks them against what the sample says it wrote.

usage: check_surface.py SAMPLE_EXE OUT_DIR [--blender BLENDER SCRIPT]

Own reader: PLY (binary_little_endian and ascii), OBJ, VTU (inline base64), PNG header.
Every surface must have the sample's vertex and face counts, be watertight (every edge in
exactly two faces), consistently oriented (every edge once each way), have Euler
characteristic 2 (all sample organisms are balls) and enclose a positive volume equal to the
sample's. Blender must import every PLY with the same vertex, face and edge counts, with
vertex colours, and find every edge manifold.
"""
import base64
import json
import math
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

PLY_TYPES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
             "float": "f", "double": "d"}


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def read_ply(path):
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    if header[0] != "ply":
        fail(f"{path}: not a PLY file")
    fmt = header[1].split()[1]
    elements = []  # (name, count, [(name, type) or (name, count type, item type)])
    for line in header[2:]:
        words = line.split()
        if words[0] == "element":
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property":
            if words[1] == "list":
                elements[-1][2].append((words[4], words[2], words[3]))
            else:
                elements[-1][2].append((words[2], words[1]))
    out = {}
    if fmt == "binary_little_endian":
        pos = end
        for name, count, props in elements:
            rows = []
            for _ in range(count):
                row = {}
                for p in props:
                    if len(p) == 3:
                        (n,) = struct.unpack_from("<" + PLY_TYPES[p[1]], data, pos)
                        pos += struct.calcsize(PLY_TYPES[p[1]])
                        item = PLY_TYPES[p[2]]
                        row[p[0]] = list(struct.unpack_from("<" + item * n, data, pos))
                        pos += n * struct.calcsize(item)
                    else:
                        (row[p[0]],) = struct.unpack_from("<" + PLY_TYPES[p[1]], data, pos)
                        pos += struct.calcsize(PLY_TYPES[p[1]])
                rows.append(row)
            out[name] = rows
        if pos != len(data):
            fail(f"{path}: {len(data) - pos} bytes after the last element")
    elif fmt == "ascii":
        tokens = data[end:].decode("ascii").split()
        pos = 0
        for name, count, props in elements:
            rows = []
            for _ in range(count):
                row = {}
                for p in props:
                    if len(p) == 3:
                        n = int(tokens[pos])
                        row[p[0]] = [int(t) for t in tokens[pos + 1:pos + 1 + n]]
                        pos += 1 + n
                    else:
                        row[p[0]] = float(tokens[pos]) if p[1] in ("float", "double") else int(tokens[pos])
                        pos += 1
                rows.append(row)
            out[name] = rows
        if pos != len(tokens):
            fail(f"{path}: {len(tokens) - pos} values after the last element")
    else:
        fail(f"{path}: unexpected format {fmt}")
    points = [(v["x"], v["y"], v["z"]) for v in out["vertex"]]
    colours = [(v["red"], v["green"], v["blue"]) for v in out["vertex"]]
    faces = [tuple(f["vertex_indices"]) for f in out["face"]]
    return points, colours, faces


def read_obj(path):
    points, colours, faces = [], [], []
    for line in path.read_text().splitlines():
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if words[0] == "v":
            points.append(tuple(float(w) for w in words[1:4]))
            colours.append(tuple(round(float(w) * 255) for w in words[4:7]))
        elif words[0] == "f":
            faces.append(tuple(int(w.split("/")[0]) - 1 for w in words[1:]))
    return points, colours, faces


def check_surface(name, points, colours, faces, expected):
    n = len(points)
    if n != expected["vertices"] or len(faces) != expected["faces"]:
        fail(f"{name}: {n} vertices, {len(faces)} faces; the sample wrote {expected['vertices']}, {expected['faces']}")
    directed = {}
    for f in faces:
        if len(f) != 3 or min(f) < 0 or max(f) >= n:
            fail(f"{name}: bad face {f}")
        for k in range(3):
            e = (f[k], f[(k + 1) % 3])
            directed[e] = directed.get(e, 0) + 1
    undirected = {}
    for (a, b), c in directed.items():
        key = (min(a, b), max(a, b))
        undirected[key] = undirected.get(key, 0) + c
    open_or_nonmanifold = [e for e, c in undirected.items() if c != 2]
    if open_or_nonmanifold:
        fail(f"{name}: {len(open_or_nonmanifold)} edges not in exactly two faces, e.g. {open_or_nonmanifold[0]}")
    misoriented = [e for e, c in directed.items() if c != 1 or (e[1], e[0]) not in directed]
    if misoriented:
        fail(f"{name}: {len(misoriented)} edges not traversed once each way, e.g. {misoriented[0]}")
    euler = n - len(undirected) + len(faces)
    if euler != 2 or len(undirected) != expected["edges"]:
        fail(f"{name}: Euler characteristic {euler} with {len(undirected)} edges (sample: 2, {expected['edges']})")
    volume = 0.0
    for a, b, c in faces:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = points[a], points[b], points[c]
        volume += (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6
    if not volume > 0 or not math.isclose(volume, expected["volume"], rel_tol=1e-4):
        fail(f"{name}: encloses volume {volume}, the sample's surface {expected['volume']}")
    if any(not all(0 <= c <= 255 for c in rgb) for rgb in colours):
        fail(f"{name}: a colour outside 0..255")
    print(f"ok {name}: {n} vertices, {len(faces)} faces, {len(undirected)} edges, Euler 2, volume {volume:.4f}, "
          f"{len(set(colours))} distinct colours")
    return len(set(colours))


def read_vtu_inline(path):
    root = ET.parse(path).getroot()
    piece = root.find("UnstructuredGrid/Piece")
    arrays = {}
    for a in root.iter("DataArray"):
        raw = base64.b64decode(a.text.strip())
        (size,) = struct.unpack_from("<Q", raw)
        fmt = {"Float64": "d", "Int32": "i", "Int64": "q", "UInt8": "B"}[a.get("type")]
        arrays[a.get("Name")] = struct.unpack_from("<" + fmt * (size // struct.calcsize(fmt)), raw, 8)
    return int(piece.get("NumberOfPoints")), int(piece.get("NumberOfCells")), arrays


def main():
    args = sys.argv[1:]
    blender = None
    if "--blender" in args:
        i = args.index("--blender")
        blender = args[i + 1:i + 3]
        args = args[:i]
    sample, out = args[0], Path(args[1])
    run = subprocess.run([sample, str(out)], capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"sample exited {run.returncode}: {run.stderr}")
    expected = json.loads(run.stdout)

    for name, counts in expected["files"].items():
        reader = read_obj if name.endswith(".obj") else read_ply
        distinct = check_surface(name, *reader(out / name), counts)
        if name.startswith("ball") and distinct < 20:
            fail(f"{name}: only {distinct} distinct colours for a smooth protein gradient")

    points, cells, arrays = read_vtu_inline(out / expected["vtu"]["file"])
    if points != expected["vtu"]["points"] or cells != expected["vtu"]["tets"]:
        fail(f"ball.vtu: {points} points, {cells} cells")
    if set(arrays["types"]) != {10} or len(arrays["connectivity"]) != 4 * cells:
        fail("ball.vtu: cells are not all VTK_TETRA (10) with 4 corners")
    if list(arrays["offsets"]) != [4 * (i + 1) for i in range(cells)]:
        fail("ball.vtu: offsets are not 4, 8, ...")
    if max(abs(z) for z in arrays["Points"][2::3]) == 0:
        fail("ball.vtu: every z is 0")
    print(f"ok ball.vtu: {points} points, {cells} tetrahedra (VTK_TETRA), Bicoid point data")

    png = (out / expected["png"]).read_bytes()
    if png[:8] != b"\x89PNG\r\n\x1a\n" or struct.unpack(">II", png[16:24]) != (960, 720):
        fail("ball.png: not a 960x720 PNG")
    print("ok ball.png: 960x720 PNG")

    if blender:
        plys = [str(out / n) for n in expected["files"] if n.endswith(".ply")]
        run = subprocess.run([blender[0], "-b", "--factory-startup", "-noaudio", "--python-exit-code", "1",
                              "--python", blender[1], "--"] + plys, capture_output=True, text=True, timeout=280)
        results = [json.loads(l[len("SDS_BLENDER "):]) for l in run.stdout.splitlines() if l.startswith("SDS_BLENDER ")]
        if run.returncode != 0 or len(results) != len(plys):
            fail(f"blender exited {run.returncode} with {len(results)} of {len(plys)} files read:\n"
                 f"{run.stdout[-3000:]}\n{run.stderr[-3000:]}")
        for r in results:
            name = str(Path(r["file"]).relative_to(out))
            want = expected["files"][name]
            if (r["vertices"], r["faces"], r["edges"]) != (want["vertices"], want["faces"], want["edges"]):
                fail(f"blender read {name} as {r['vertices']} vertices, {r['faces']} faces, {r['edges']} edges; "
                     f"written: {want['vertices']}, {want['faces']}, {want['edges']}")
            if not r["manifold"]:
                fail(f"blender finds a non-manifold edge in {name}")
            if not r["colours"]:
                fail(f"blender found no vertex colours in {name}")
            print(f"ok blender {name}: {r['vertices']} vertices, {r['faces']} faces, {r['edges']} edges, "
                  f"manifold, vertex colours")
    print("all surface outputs read back")


if __name__ == "__main__":
    main()
