#!/usr/bin/env python3
"""Runs sds_io_sample into OUT_DIR, then reads everything back with python's own parsers:
series.pvd and the inline-base64 .vtu with xml.etree, the appended-raw .vtu by splitting its
bytes, every .svg with xml.etree (one cell path per point), PNG headers, stats.csv with csv.
Usage: check_outputs.py SDS_IO_SAMPLE OUT_DIR"""
import base64, csv, os, shutil, struct, subprocess, sys
import xml.etree.ElementTree as ET

NUMPY_TYPES = {"Float64": "d", "Int64": "q", "Int32": "i", "UInt8": "B"}


def decode(kind, payload):
    fmt = NUMPY_TYPES[kind]
    return list(struct.unpack("<%d%s" % (len(payload) // struct.calcsize(fmt), fmt), payload))


def read_vtu(path):
    """{(section, name): values} and the Piece attributes, for both encodings we write."""
    data = open(path, "rb").read()
    cut = data.find(b"<AppendedData")
    appended = b""
    if cut >= 0:  # raw appended data is not XML: parse the head, slice the bytes
        start = data.index(b"_", cut) + 1
        appended = data[start:]
        data = data[:cut] + b"</VTKFile>"
    root = ET.fromstring(data)
    assert root.get("type") == "UnstructuredGrid" and root.get("header_type") == "UInt64", root.attrib
    arrays = {}
    for section in root.iter():
        for a in section.findall("DataArray"):
            if a.get("format") == "appended":
                off = int(a.get("offset"))
                (n,) = struct.unpack("<Q", appended[off:off + 8])
                payload = appended[off + 8:off + 8 + n]
            else:
                assert a.get("format") == "binary", a.attrib
                raw = base64.b64decode(a.text.strip())
                (n,) = struct.unpack("<Q", raw[:8])
                payload = raw[8:8 + n]
            assert len(payload) == n, (path, a.attrib)
            arrays[(section.tag, a.get("Name"))] = decode(a.get("type"), payload)
    return root.find("UnstructuredGrid/Piece").attrib, arrays


def check_vtu(path):
    piece, arrays = read_vtu(path)
    n, m = int(piece["NumberOfPoints"]), int(piece["NumberOfCells"])
    pts = arrays[("Points", "Points")]
    conn = arrays[("Cells", "connectivity")]
    assert len(pts) == 3 * n and len(conn) == 3 * m and arrays[("Cells", "types")] == [5] * m
    assert arrays[("Cells", "offsets")] == [3 * (i + 1) for i in range(m)]
    for t in range(m):  # every triangle positively oriented
        a, b, c = conn[3 * t:3 * t + 3]
        ax, ay, bx, by, cx, cy = pts[3 * a], pts[3 * a + 1], pts[3 * b], pts[3 * b + 1], pts[3 * c], pts[3 * c + 1]
        assert (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0, (path, t)
    for name in ("radius", "Wnt", "gene.wingless", "tissue"):
        assert len(arrays[("PointData", name)]) == n, (path, name)
    assert set(arrays[("PointData", "tissue")]) <= {0, 1}
    return n, arrays


def main():
    sample, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([sample, out, "300"], check=True)
    pvd = ET.parse(os.path.join(out, "series.pvd")).getroot()
    sets = pvd.findall("Collection/DataSet")
    assert [d.get("file") for d in sets] == ["frames/step_%06d.vtu" % s for s in (0, 10, 20)], sets
    assert [float(d.get("timestep")) for d in sets] == [0.0, 0.5, 1.0]
    for d in sets:
        n, _ = check_vtu(os.path.join(out, d.get("file")))
        stem = os.path.join(out, d.get("file"))[:-4]
        svg = ET.parse(stem + ".svg").getroot()
        paths = [p for p in svg.iter("{http://www.w3.org/2000/svg}path") if p.get("class") == "cell"]
        assert len(paths) == n, (stem, len(paths), n)
        png = open(stem + ".png", "rb").read(24)
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", png[16:24]) == (960, 720)
    _, raw = read_vtu(os.path.join(out, "frames/step_000020.vtu"))
    _, b64 = read_vtu(os.path.join(out, "frames/step_000020.b64.vtu"))
    assert raw == b64, "the two encodings disagree"
    rows = list(csv.reader(open(os.path.join(out, "stats.csv"))))
    assert rows[0] == ["step", "time", "cells", "simplices", "total Wnt"] and len(rows) == 4, rows
    assert [int(r[0]) for r in rows[1:]] == [0, 10, 20]
    leftovers = [f for _, _, fs in os.walk(out) for f in fs if ".tmp." in f]
    assert not leftovers, leftovers
    print("io outputs read back: ok")


if __name__ == "__main__":
    main()
