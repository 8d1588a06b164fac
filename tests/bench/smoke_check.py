#!/usr/bin/env python3
"""Smoke test for the check benchmark: generate a genome of N lines and check it.

Fails if the genome does not have exactly N lines or if `sdsc check` exits
non-zero or prints anything. No timing.

usage: smoke_check.py SDSC OUT.genome LINES
"""
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_genome  # noqa: E402


def main() -> int:
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sdsc, out, lines = sys.argv[1], sys.argv[2], int(sys.argv[3])
    text = gen_genome.generate(lines)
    if text.count("\n") != lines:
        sys.exit(f"gen_genome wrote {text.count(chr(10))} lines, not {lines}")
    with open(out, "w", encoding="utf-8") as f:
        f.write(text)
    p = subprocess.run([sdsc, "check", "--color=never", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True)
    if p.returncode != 0 or p.stdout or p.stderr:
        sys.stderr.write(p.stdout + p.stderr)
        sys.exit(f"sdsc check {out}: exit {p.returncode}; the generated genome must check without diagnostics")
    # The genome exercises what the generator promises.
    for needle in ("module relay", "use relay", "use band", "divide along", "move along", "become", "die;",
                   "set timer", "world {", "embryo {"):
        if needle not in text:
            sys.exit(f"generated genome lacks '{needle}'")
    print(f"ok: {lines} lines, {len(text.encode())} bytes, checked cleanly")
    return 0


if __name__ == "__main__":
    sys.exit(main())
