#!/usr/bin/env python3
"""`sdsc doc`: a module's documentation from its comments and declarations.

- a genome file: the exact text of tests/stdlib/genomes/documented.doc (header block,
  params with defaults, ranges and trailing comments, block and line comments above
  declarations, genes, tissues, module parameters with their own comments, instances);
  set SDS_UPDATE_GOLDEN=1 to rewrite it.
- a stdlib module by name, from another directory: std.segments shows its header, the
  band module's parameters with their defaults and comments; every stdlib module
  documents itself (exit 0, a header, each declared module listed).
- errors: an unknown name exits 1 with a did-you-mean; `sdsc doc std` lists std's
  modules; a file with a syntax error exits 1
  with the diagnostic; no argument exits 2.
Usage: test_doc.py SDSC OUT_DIR"""
import os, re, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from sdsrun import check  # noqa: E402

sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
os.makedirs(out, exist_ok=True)


def doc(*args, cwd=out):
    return subprocess.run([sdsc, "doc"] + list(args), capture_output=True, text=True, cwd=cwd)


genomes = os.path.join(HERE, "genomes")
r = doc("documented.genome", cwd=genomes)
golden = os.path.join(genomes, "documented.doc")
if os.environ.get("SDS_UPDATE_GOLDEN"):
    open(golden, "w").write(r.stdout)
expected = open(golden).read()
if r.stdout != expected:
    open(os.path.join(out, "documented.doc.actual"), "w").write(r.stdout)
check(r.returncode == 0 and r.stdout == expected,
      "doc of a genome file matches documented.doc (actual in %s/documented.doc.actual)" % out)

r = doc("std.segments")
check(r.returncode == 0, "sdsc doc std.segments exits 0 from another directory")
check("Drosophila-like segmentation" in r.stdout.split("Modules:")[0], "the header comment comes first")
check(re.search(r"^\s+low = 0\.2\s+activation threshold$", r.stdout, re.M) is not None,
      "a module parameter's default and trailing comment")
check(re.search(r"^\s+Band \{ diffusion = 0, decay = turnover \}\s+the band's marker$", r.stdout, re.M) is not None,
      "a protein's settings and comment")
check("segments.genome)" in r.stdout.splitlines()[0], "the title names the file read")

stdlib = os.path.join(HERE, "..", "..", "stdlib", "std")
for name in sorted(f[:-7] for f in os.listdir(stdlib) if f.endswith(".genome")):
    r = doc("std." + name)
    text = open(os.path.join(stdlib, name + ".genome")).read()
    modules = re.findall(r"^module (\w+)\(", text, re.M)
    listed = all(re.search(r"^  %s\(" % m, r.stdout, re.M) for m in modules)
    header = r.stdout.split("\n")[2].strip()
    check(r.returncode == 0 and header.startswith("std.%s:" % name) and listed,
          "std.%s documents itself: header '%s...', %d modules listed" % (name, header[:40], len(modules)))

r = doc("std.segmnts")
check(r.returncode == 1 and "did you mean 'std.segments'?" in r.stderr, "a misspelt module: exit 1 and a suggestion")
r = doc("std")
check(r.returncode == 1 and re.search(r"modules in 'std': .*std\.gradient.*std\.segments", r.stderr) is not None,
      "a namespace: exit 1, listing its modules")
r = doc("no_such_file.genome")
check(r.returncode == 1 and "no_such_file.genome" in r.stderr, "a missing file: exit 1")
bad = os.path.join(out, "bad.genome")
open(bad, "w").write("// bad\nprotein { }\n")
r = doc(bad)
check(r.returncode == 1 and "bad.genome:2:" in r.stderr, "a syntax error: exit 1 with its diagnostic")
r = subprocess.run([sdsc, "doc"], capture_output=True, text=True)
check(r.returncode == 2, "no module named: exit 2")
