#!/usr/bin/env python3
"""Runs `sdsc check` on a genome with inline expectations and compares.

Expectations are comments in the genome itself:
    // expect error 5:14 unknown protein 'Bicod'
    // expect warning 7:3 ...
    // expect note 2:1 first defined here
    // expect error lib/b.genome:1:8 import cycle      (a diagnostic in another file)
The text after the position must occur in the message. A position without a
file means the genome itself; a file is relative to the genome's folder.
Every error sdsc reports must be expected, and every expectation must be met
(notes and other files' warnings need not be expected). With no `expect error`
the file must check cleanly (exit 0); with one, sdsc must exit 1.
Extra arguments for sdsc can be given as `// sdsc-args: -I lib`, environment
variables as `// sdsc-env: SDS_PATH=dir`; SDS_PATH is otherwise unset, so a
test never depends on the environment it runs in.
"""
import json, os, re, subprocess, sys

EXPECT = re.compile(r"//\s*expect (error|warning|note) (?:([^\s:]+):)?(\d+):(\d+)\s+(.*?)\s*$")
ARGS = re.compile(r"//\s*sdsc-args:\s*(.*)$")
ENV = re.compile(r"//\s*sdsc-env:\s*([A-Za-z_][A-Za-z0-9_]*)=(\S*)\s*$")


def main():
    sdsc, genome = sys.argv[1], sys.argv[2]
    if os.sep in sdsc:  # it runs in the genome's folder
        sdsc = os.path.abspath(sdsc)
    with open(genome, encoding="utf-8", errors="replace") as f:
        text = f.read()
    cwd = os.path.dirname(os.path.abspath(genome))
    me = os.path.realpath(genome)

    def where(path):
        return os.path.realpath(os.path.join(cwd, path)) if path else me

    def found(path):  # a diagnostic's file; "" for one about no file (e.g. the command line)
        return os.path.realpath(os.path.join(cwd, path)) if path else "<no file>"

    expected, extra = [], []
    env = dict(os.environ)
    env.pop("SDS_PATH", None)
    for line in text.splitlines():
        m = EXPECT.search(line)
        if m:
            expected.append((m.group(1), where(m.group(2)), int(m.group(3)), int(m.group(4)), m.group(5)))
        a = ARGS.search(line)
        if a:
            extra += a.group(1).split()
        e = ENV.search(line)
        if e:
            env[e.group(1)] = e.group(2)
    proc = subprocess.run([sdsc, "check", "--diagnostics=json", *extra, os.path.basename(genome)],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=60)
    if proc.returncode not in (0, 1):
        print(f"sdsc exited {proc.returncode}\n{proc.stderr}")
        return 1
    got = []
    for d in json.loads(proc.stdout)["diagnostics"]:
        got.append((d["severity"], found(d["file"]), d["line"], d["column"], d["message"]))
        for n in d["notes"]:
            got.append(("note", found(n["file"]), n["line"], n["column"], n["message"]))
    ok = True
    want_errors = any(e[0] == "error" for e in expected)
    if proc.returncode != (1 if want_errors else 0):
        print(f"exit code {proc.returncode}, expected {1 if want_errors else 0}")
        ok = False
    unmatched = list(got)
    show = lambda path: os.path.relpath(path, cwd)
    for sev, path, line, col, msg in expected:
        hit = next((g for g in unmatched if g[:4] == (sev, path, line, col) and msg in g[4]), None)
        if hit is None:
            print(f"missing: {sev} {show(path)}:{line}:{col} {msg}")
            ok = False
        else:
            unmatched.remove(hit)
    for g in unmatched:
        if g[0] == "error" or (g[0] == "warning" and g[1] == me):
            print(f"unexpected: {g[0]} {show(g[1])}:{g[2]}:{g[3]} {g[4]}")
            ok = False
    if not ok:
        print("--- sdsc said:")
        print(json.dumps(json.loads(proc.stdout), indent=1)[:6000])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
