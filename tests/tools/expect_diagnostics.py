#!/usr/bin/env python3
"""Runs `sdsc check` on a genome with inline expectations and compares.

Expectations are comments in the genome itself:
    // expect error 5:14 unknown protein 'Bicod'
    // expect warning 7:3 ...
    // expect note 2:1 first defined here
The text after the position must occur in the message. Every error sdsc reports
must be expected, and every expectation must be met. With no `expect error`
the file must check cleanly (exit 0); with one, sdsc must exit 1.
Extra arguments for sdsc can be given as `// sdsc-args: -I lib`.
"""
import json, os, re, subprocess, sys

EXPECT = re.compile(r"//\s*expect (error|warning|note) (\d+):(\d+)\s+(.*?)\s*$")
ARGS = re.compile(r"//\s*sdsc-args:\s*(.*)$")


def main():
    sdsc, genome = sys.argv[1], sys.argv[2]
    with open(genome, encoding="utf-8", errors="replace") as f:
        text = f.read()
    expected, extra = [], []
    for line in text.splitlines():
        m = EXPECT.search(line)
        if m:
            expected.append((m.group(1), int(m.group(2)), int(m.group(3)), m.group(4)))
        a = ARGS.search(line)
        if a:
            extra += a.group(1).split()
    cwd = os.path.dirname(os.path.abspath(genome))
    proc = subprocess.run([sdsc, "check", "--diagnostics=json", *extra, os.path.basename(genome)],
                          cwd=cwd, capture_output=True, text=True, timeout=60)
    if proc.returncode not in (0, 1):
        print(f"sdsc exited {proc.returncode}\n{proc.stderr}")
        return 1
    got = []
    for d in json.loads(proc.stdout)["diagnostics"]:
        got.append((d["severity"], d["line"], d["column"], d["message"], os.path.basename(d["file"])))
        for n in d["notes"]:
            got.append(("note", n["line"], n["column"], n["message"], os.path.basename(n["file"])))
    ok = True
    want_errors = any(e[0] == "error" for e in expected)
    if proc.returncode != (1 if want_errors else 0):
        print(f"exit code {proc.returncode}, expected {1 if want_errors else 0}")
        ok = False
    me = os.path.basename(genome)
    unmatched = list(got)
    for sev, line, col, msg in expected:
        hit = next((g for g in unmatched if g[0] == sev and g[1] == line and g[2] == col and msg in g[3]), None)
        if hit is None:
            print(f"missing: {sev} {line}:{col} {msg}")
            ok = False
        else:
            unmatched.remove(hit)
    for g in unmatched:
        if g[0] == "error" or (g[0] == "warning" and g[4] == me):
            print(f"unexpected: {g[0]} {g[4]}:{g[1]}:{g[2]} {g[3]}")
            ok = False
    if not ok:
        print("--- sdsc said:")
        print(json.dumps(json.loads(proc.stdout), indent=1)[:4000])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
