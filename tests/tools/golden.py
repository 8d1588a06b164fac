#!/usr/bin/env python3
"""Golden-file test: runs `sdsc ARGS... FILE` in FILE's directory and compares
stdout with GOLDEN. On a mismatch writes GOLDEN.actual next to it (for diffing);
with SDS_UPDATE_GOLDEN=1 rewrites the golden instead.

    golden.py SDSC GOLDEN FILE [--stderr] ARGS...

With --stderr the golden is what sdsc prints on stderr (diagnostics), sdsc may
exit 0 or 1, and FILE's folder is removed from absolute paths in the output so
the golden does not depend on where the tree is checked out. SDS_PATH is unset.
"""
import difflib, os, subprocess, sys


def main():
    sdsc, golden, genome, *args = sys.argv[1:]
    if os.sep in sdsc:  # it runs in the genome's folder
        sdsc = os.path.abspath(sdsc)
    use_stderr = bool(args) and args[0] == "--stderr"
    if use_stderr:
        args = args[1:]
    cwd = os.path.dirname(os.path.abspath(genome))
    env = dict(os.environ)
    env.pop("SDS_PATH", None)
    proc = subprocess.run([sdsc, *args, os.path.basename(genome)], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=60)
    if use_stderr:
        out = proc.stderr
        for d in {cwd, os.path.realpath(cwd)}:
            out = out.replace(d + os.sep, "")
        if proc.returncode not in (0, 1):
            print(f"sdsc exited {proc.returncode}\n{proc.stderr}")
            return 1
    else:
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
