#!/usr/bin/env python3
"""Golden-file test: runs `sdsc ARGS... FILE` in FILE's directory and compares
stdout with GOLDEN. On a mismatch writes GOLDEN.actual next to it (for diffing);
with SDS_UPDATE_GOLDEN=1 rewrites the golden instead."""
import difflib, os, subprocess, sys


def main():
    sdsc, golden, genome, *args = sys.argv[1:]
    cwd = os.path.dirname(os.path.abspath(genome))
    proc = subprocess.run([sdsc, *args, os.path.basename(genome)], cwd=cwd, capture_output=True,
                          text=True, timeout=60)
    out = proc.stdout
    if proc.returncode != 0:
        print(f"sdsc exited {proc.returncode}\n{proc.stderr}")
        return 1
    if os.environ.get("SDS_UPDATE_GOLDEN") == "1":
        with open(golden, "w") as f:
            f.write(out)
        return 0
    try:
        with open(golden) as f:
            want = f.read()
    except FileNotFoundError:
        want = ""
    if out == want:
        if os.path.exists(golden + ".actual"):
            os.remove(golden + ".actual")
        return 0
    with open(golden + ".actual", "w") as f:
        f.write(out)
    sys.stdout.writelines(difflib.unified_diff(want.splitlines(True), out.splitlines(True), golden, golden + ".actual"))
    return 1


if __name__ == "__main__":
    sys.exit(main())
