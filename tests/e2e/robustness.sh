#!/usr/bin/env bash
# Bad input never crashes, hangs or makes sdsc report an internal error.
#   bash robustness.sh SDSC WORKDIR
# Every case runs under `timeout`; a signal, a hang, exit 4 or a wrong exit code
# is a failure. Genome problems must exit 1 with a diagnostic ("error:" on
# stderr); command-line problems exit 2. All inputs are generated here,
# deterministically (random bytes from seeded Python generators).
set -u
SDSC=${1:?usage: robustness.sh SDSC WORKDIR}
W=${2:?usage: robustness.sh SDSC WORKDIR}
case $SDSC in /*) ;; *) SDSC=$PWD/$SDSC ;; esac
rm -rf "$W"
mkdir -p "$W"
cd "$W" || exit 1

failures=0
cases=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# run NAME WANT_RC LIMIT_S ARGS...: runs sdsc, leaves out.txt / err.txt, checks
# the exit code. WANT_RC may be "0|1" for either.
run() {
  local name=$1 want=$2 limit=$3
  shift 3
  cases=$((cases + 1))
  local t0 t1 rc
  t0=$(date +%s.%N)
  timeout -k 5 "$limit" "$SDSC" "$@" >out.txt 2>err.txt
  rc=$?
  t1=$(date +%s.%N)
  last_secs=$(python3 -c "print(f'{$t1 - $t0:.2f}')")
  last_rc=$rc
  echo "$(printf '%6.2fs' "$last_secs") rc=$rc $name"
  if [[ $rc == 124 || $rc == 137 ]]; then
    fail "$name: hung (killed after ${limit}s)"
    return 1
  fi
  if ((rc > 128)); then
    fail "$name: killed by signal $((rc - 128)); stderr: $(head -c 400 err.txt)"
    return 1
  fi
  if [[ $rc == 4 ]]; then
    fail "$name: internal error (exit 4): $(head -c 600 err.txt)"
    return 1
  fi
  if ! [[ "|$want|" == *"|$rc|"* ]]; then
    fail "$name: exit $rc, expected $want; stderr: $(head -c 600 err.txt)"
    return 1
  fi
  if [[ $rc == 1 && " $* " != *" --diagnostics=json "* ]] && ! grep -q "error:" err.txt; then
    fail "$name: exit 1 without a diagnostic; stderr: $(head -c 300 err.txt)"
    return 1
  fi
  if [[ $rc == 2 ]] && ! [[ -s err.txt ]]; then
    fail "$name: exit 2 without saying what is wrong with the command line"
    return 1
  fi
  return 0
}

# expect_text NAME FILE TEXT: FILE (err.txt/out.txt) contains TEXT (fixed string).
expect_text() {
  if ! grep -qF -- "$3" "$2"; then
    fail "$1: expected '$3' in $2; got: $(head -c 600 "$2")"
  fi
}

# check_genome NAME WANT_RC LIMIT FILE [TEXT]: `sdsc check FILE`, and the JSON
# form of the same, which must parse. check_text_only: without the JSON run
# (for the slow cases).
check_text_only() {
  local name=$1 want=$2 limit=$3 file=$4 text=${5:-}
  if run "$name" "$want" "$limit" check "$file" && [[ -n $text ]]; then
    expect_text "$name" err.txt "$text"
  fi
}
check_genome() {
  local name=$1 want=$2 limit=$3 file=$4 text=${5:-}
  check_text_only "$@"
  if run "$name (json)" "$want" "$limit" check --diagnostics=json "$file"; then
    if ! python3 -m json.tool out.txt >/dev/null 2>json.err; then
      fail "$name (json): --diagnostics=json is not valid JSON: $(head -c 300 json.err)"
    elif [[ $last_rc == 1 ]] && ! python3 -c "import json,sys; d=json.load(open('out.txt')); sys.exit(0 if d['errors'] > 0 and d['diagnostics'] else 1)"; then
      fail "$name (json): exit 1 but the JSON lists no error"
    fi
  fi
}

pyrandom() {  # pyrandom SEED BYTES FILE: reproducible random bytes
  python3 -c "import random,sys; r=random.Random($1); sys.stdout.buffer.write(r.randbytes($2))" >"$3"
}

# --- random bytes, several seeds and sizes -----------------------------------
for seed in 1 2 3 4 5 6 7 8; do
  size=$(((seed * 7919) % 65536 + 1))
  pyrandom "$seed" "$size" "random$seed.genome"
  check_genome "random bytes (seed $seed, $size bytes)" 1 30 "random$seed.genome"
done

# Random token soup: random sequences of the language's tokens reach far deeper
# into the parser and checker than random bytes do.
python3 - <<'EOF'
import random
toks = ("import as module use param protein tissue state field gene when activity produce consume grow "
        "divide die move become set along toward away from speed world embryo where and or not in is true "
        "false ( ) [ ] { } ; , . = : + - * / ^ < <= > >= == != 0 1 0.5 1e-3 x y P Q g m s "
        "\"lib.genome\" disk radius cells grad random dimensions dt").split()
for seed in range(1, 9):
    r = random.Random(seed)
    with open(f"soup{seed}.genome", "w") as f:
        f.write(" ".join(r.choice(toks) for _ in range(r.randint(10, 4000))))
# Token soup that starts like a genome: valid declarations, then garbage.
r = random.Random(99)
with open("soup_decl.genome", "w") as f:
    f.write("protein P { diffusion = 0.1; decay = 0.01; }\ntissue a, b;\nstate s = 0;\n")
    for i in range(300):
        f.write(f"gene g{i} {{ when " + " ".join(r.choice(toks) for _ in range(r.randint(1, 12))) + "; }\n")
EOF
for seed in 1 2 3 4 5 6 7 8; do
  check_genome "token soup (seed $seed)" "0|1" 30 "soup$seed.genome"
done
check_genome "token soup after valid declarations" "0|1" 30 soup_decl.genome

# --- invalid UTF-8 -----------------------------------------------------------
printf 'param a = 1; // \xff here\n' >bad_utf8.genome
check_genome "invalid UTF-8 (0xFF)" 1 30 bad_utf8.genome "bad_utf8.genome:1:17: error: invalid UTF-8"
printf 'param a = 1;\nparam b = \xc0\xaf;\n' >overlong.genome
check_genome "invalid UTF-8 (overlong '/')" 1 30 overlong.genome "overlong.genome:2:11: error: invalid UTF-8"
printf 'param a = 1; // \xed\xa0\x80 surrogate\n' >surrogate.genome
check_genome "invalid UTF-8 (a surrogate)" 1 30 surrogate.genome "invalid UTF-8"
printf 'param a = 1; // truncated \xe2\x82' >truncated.genome
check_genome "invalid UTF-8 (truncated at end of file)" 1 30 truncated.genome "invalid UTF-8"
printf 'param \xc3\xa9t\xc3\xa9 = 1;\n' >unicode_name.genome
check_genome "non-ASCII letters in a name" 1 30 unicode_name.genome "error:"

# --- NUL bytes, BOM, CRLF ----------------------------------------------------
printf 'param a = 1;\0\0param b = 2;\n' >nul.genome
check_genome "NUL bytes" 1 30 nul.genome "nul.genome:1:13: error: unexpected character '\x00'"
printf '\0\0\0\0' >only_nul.genome
check_genome "only NUL bytes" 1 30 only_nul.genome "error:"
printf '\xef\xbb\xbfparam a = 1;\nprotein P { diffusion = 0.1; decay = a; }\n' >bom.genome
check_genome "a UTF-8 byte-order mark" 0 30 bom.genome
printf '\xef\xbb\xbfparam a = b;\n' >bom_error.genome
check_genome "an error after a byte-order mark" 1 30 bom_error.genome "bom_error.genome:1:11: error: unknown name 'b'"
printf 'param a = 1;\r\nprotein P { diffusion = 0.1; decay = a; }\r\ngene g { when P > 0.5; produce P 0.1; }\r\n' >crlf.genome
check_genome "CRLF line endings" 0 30 crlf.genome
printf 'param a = 1;\r\nparam b = c;\r\n' >crlf_error.genome
check_genome "an error in a CRLF file" 1 30 crlf_error.genome "crlf_error.genome:2:11: error: unknown name 'c'"
if grep -q $'\r' err.txt; then fail "an error in a CRLF file: the quoted source line keeps its '\\r'"; fi
printf 'param a = 1;\rparam b = c;\r' >cr_only.genome
check_genome "old Mac CR-only line endings" 1 30 cr_only.genome "error:"

# --- unterminated things -----------------------------------------------------
printf 'import "lib/never.genome\nparam a = 1;\n' >unterminated_string.genome
check_genome "an unterminated string" 1 30 unterminated_string.genome "unterminated string"
printf 'param a = 1;\n/* this comment\nnever ends\n' >unterminated_comment.genome
check_genome "an unterminated block comment" 1 30 unterminated_comment.genome "unterminated comment"
printf 'gene g { when x > 1; produce' >unterminated_block.genome
check_genome "a file that stops mid-statement" 1 30 unterminated_block.genome "end of file"
printf '"' >lone_quote.genome
check_genome "a lone quote" 1 30 lone_quote.genome "unterminated string"
printf '/*' >lone_comment.genome
check_genome "a lone comment opener" 1 30 lone_comment.genome "unterminated comment"

# --- empty and whitespace-only files: an empty library module ---------------
: >empty.genome
check_genome "an empty file" 0 30 empty.genome
run "an empty file (emit --ast)" 0 30 emit empty.genome --ast
printf '  \n\t\n// only a comment\n/* and a block */\n' >blank.genome
check_genome "a file of whitespace and comments" 0 30 blank.genome

# --- pathological nesting and length -----------------------------------------
python3 - <<'EOF'
def w(name, text):
    with open(name, "w") as f:
        f.write(text)
w("parens.genome", "param a = " + "(" * 10000 + "1" + ")" * 10000 + ";\n")
w("parens_open.genome", "param a = " + "(" * 10000 + "\n")
w("braces.genome", "gene g " + "{" * 10000 + "\n")
w("minus.genome", "param a = " + "-" * 100000 + "1;\n")
w("nots.genome", "gene g { when " + "not " * 100000 + "true; }\n")
w("sum.genome", "param a = " + "+".join(["1"] * 200000) + ";\n")
w("pow.genome", "param a = " + "^".join(["1"] * 200000) + ";\n")
w("args.genome", "param a = min(" + ",".join(["1"] * 200000) + ");\n")
w("qualified.genome", "gene g { when " + ".".join(["a"] * 200000) + " > 1; }\n")
w("long_line.genome", "param a = 1; " * 100000 + "\n")
w("long_name.genome", "param " + "a" * 1000000 + " = 1;\nparam b = " + "a" * 999999 + ";\n")
w("long_number.genome", "param a = " + "9" * 1000000 + ";\n")
w("many_errors.genome", "param a = zz;\n" * 50000)
EOF
check_genome "10,000 nested parentheses" 1 30 parens.genome "nested too deeply"
check_genome "10,000 unclosed parentheses" 1 30 parens_open.genome "error:"
check_genome "10,000 nested braces" 1 30 braces.genome "error:"
check_genome "100,000 unary minuses" 1 30 minus.genome "error:"
check_genome "100,000 nots" 1 30 nots.genome "error:"
check_genome "a 200,000-term sum" 1 30 sum.genome "error:"
check_genome "a 200,000-term power tower" 1 30 pow.genome "error:"
check_genome "a call with 200,000 arguments" 1 30 args.genome "error:"
check_genome "a 200,000-part qualified name" 1 30 qualified.genome "error:"
check_text_only "100,000 statements on one line" 1 30 long_line.genome "duplicate definition"
check_genome "a 1,000,000-character name" 1 30 long_name.genome "unknown name"
check_genome "a 1,000,000-digit number" 1 30 long_number.genome "error:"
check_text_only "50,000 errors" 1 30 many_errors.genome "more errors not shown"

# Just under the limits: deep but legal, must still work (parser and checker recurse).
python3 - <<'EOF'
with open("deep_ok.genome", "w") as f:
    f.write("param a = " + "(" * 250 + "1" + ")" * 250 + ";\n")
    f.write("param b = " + "-" * 19000 + "1;\n")
    f.write("param c = " + "+".join(["1"] * 9000) + ";\n")
    f.write("param d = " + "^".join(["1"] * 9000) + ";\n")
    f.write("gene g { when " + "not " * 19000 + "true; }\n")
EOF
check_genome "deep but within the limits" 0 30 deep_ok.genome
# The AST dump indents by depth: it must not grow with the square of it.
if run "deep but within the limits (emit --ast)" 0 30 emit deep_ok.genome --ast; then
  size=$(wc -c <out.txt)
  ((size < 20000000)) || fail "deep but within the limits (emit --ast): $size bytes of output for a $(wc -c <deep_ok.genome)-byte file"
fi

# --- big files: 10 MB of garbage and a 10 MB genome -----------------------------
# Each is checked for its result and for not hanging (300 s, several times what a loaded
# 2-core machine needs); the time each took is printed, never asserted: speed belongs to
# benchmarks, and a timed test fails on a busy machine for no fault of the code.
pyrandom 42 $((10 * 1024 * 1024)) garbage10m.genome
check_genome "10 MB of random bytes" 1 300 garbage10m.genome "error:"
python3 - <<'EOF'
import random
r = random.Random(7)
size = 10 * 1024 * 1024
parts = ["// A 10 MB genome: many proteins, genes, params and module instances.\n",
         "module band(Signal: protein, low = 0.2, high = 0.5) {\n"
         "  protein Band { diffusion = 0; decay = 0.05; }\n"
         "  gene express { when Signal in [low, high]; produce Band 0.2; }\n}\n",
         "tissue epi, mes;\nstate timer = 0;\n"]
n, i = sum(map(len, parts)), 0
while n < size:
    lo = round(r.random() * 0.4, 3)
    block = (f"param k{i} = {r.random():.4f} in [0, 1];\n"
             f"protein P{i} {{ diffusion = {r.random():.3f}; decay = k{i}; }}\n"
             f"field F{i} = clamp(y / 10 + k{i}, 0, 1);\n"
             f"gene g{i} {{ when P{i} > 0.3 and not is mes or F{i} in [{lo}, {lo + 0.3:.3f}]; "
             f"produce P{i} 0.1 * k{i}; set timer = timer + dt; }}\n"
             f"use band(P{i}, low = {lo}) as b{i};\n")
    parts.append(block)
    n += len(block)
    i += 1
parts.append("world { dimensions = 2; dt = 0.01; steps = 10; }\n"
             "embryo { shape = disk(radius = 10, cells = 100); tissue mes where on_boundary; set P0 = 1 where x < 0; }\n")
open("big10m.genome", "w").write("".join(parts))
EOF
check_text_only "a 10 MB genome" 0 300 big10m.genome
run "a 10 MB genome (emit --ast)" 0 300 emit big10m.genome --ast
# ... and the same genome with an error every so often.
python3 -c "
import re
t = open('big10m.genome').read()
t = re.sub(r'produce P(\d*7) ', r'produce Q\1 ', t)
open('big10m_errors.genome', 'w').write(t)"
check_text_only "a 10 MB genome with errors" 1 300 big10m_errors.genome "unknown protein"

# --- semantic blow-ups: deep and exponential structure -----------------------
python3 - <<'EOF'
def w(name, text):
    with open(name, "w") as f:
        f.write(text)
n = 100000
w("param_chain.genome", "".join(f"param a{i} = a{i + 1} + 1;\n" for i in range(n)) + f"param a{n} = 1;\n")
w("field_chain.genome", "".join(f"field f{i} = f{i + 1} + 1;\n" for i in range(n)) + f"field f{n} = 1;\n")
w("field_cycle.genome", "".join(f"field f{i} = f{(i + 1) % n} + 1;\n" for i in range(n)))
m = 20000
w("module_chain.genome", "".join(f"module m{i}() {{ use m{i + 1}() as u; }}\n" for i in range(m))
  + f"module m{m}() {{ protein P {{ }} }}\nuse m0() as top;\n")
# Each module instantiates the one below it twice: 2^40 instances if nothing stops it.
w("module_doubling.genome", "module m0() { protein P { diffusion = 0; decay = 0; } }\n"
  + "".join(f"module m{i}() {{ use m{i - 1}() as a; use m{i - 1}() as b; }}\n" for i in range(1, 41))
  + "use m40() as top;\n")
# ... and the same without a use: a library module is checked on its own.
w("module_doubling_lib.genome", "module m0() { protein P { diffusion = 0; decay = 0; } }\n"
  + "".join(f"module m{i}() {{ use m{i - 1}() as a; use m{i - 1}() as b; }}\n" for i in range(1, 41)))
# ... with a long expression in the bottom one: counting items alone let 10^5 copies through.
w("module_doubling_long.genome", "module m0() { gene g { activity " + " + ".join(["x"] * 9000) + "; } }\n"
  + "".join(f"module m{i}() {{ use m{i - 1}() as a; use m{i - 1}() as b; }}\n" for i in range(1, 41))
  + "use m40() as top;\n")
# A module argument that doubles at every level: 2^60 operations if substituted blindly.
w("argument_doubling.genome", "param r = 0.5;\nmodule m0(v = 0) { protein P { diffusion = v; decay = 0; } }\n"
  + "".join(f"module m{i}(v = 0) {{ use m{i - 1}(v = v + v) as a; }}\n" for i in range(1, 61))
  + "use m60(v = r) as top;\n")
w("self_use.genome", "module m() { use m() as again; }\nuse m() as top;\n")
w("mutual_use.genome", "module a() { use b() as x; }\nmodule b() { use a() as y; }\nuse a() as top;\n")
EOF
check_text_only "a chain of 100,000 params" 1 60 param_chain.genome "params that each depend on the next"
check_text_only "a chain of 100,000 fields" 0 60 field_chain.genome
check_text_only "a cycle of 100,000 fields" 1 60 field_cycle.genome "cycle"
check_text_only "a chain of 20,000 modules" 1 60 module_chain.genome "nested too deeply"
check_genome "modules that double at every level (40 levels)" 1 60 module_doubling.genome "too many module instances"
check_text_only "modules that double, with a long expression at the bottom" 1 60 module_doubling_long.genome "too many module instances"
check_genome "a library of modules that double (40 levels)" 1 60 module_doubling_lib.genome "too many module instances"
check_genome "a module argument that doubles (60 levels)" 1 60 argument_doubling.genome "module arguments expand"
python3 - <<'PY'
# Deep but within the limits: must check cleanly.
n, m = 9000, 900
open("param_chain_ok.genome", "w").write("".join(f"param a{i} = a{i + 1} + 1;\n" for i in range(n)) + f"param a{n} = 1;\n")
open("module_chain_ok.genome", "w").write(
    "".join(f"module m{i}(k = 1) {{ use m{i + 1}(k = k + 1) as u; gene g {{ when k > 0; }} }}\n" for i in range(m))
    + f"module m{m}(k = 1) {{ protein P {{ diffusion = 0; decay = 0; }} }}\nuse m0() as top;\n")
PY
check_genome "a chain of 9,000 params" 0 60 param_chain_ok.genome
check_genome "a chain of 900 modules" 0 60 module_chain_ok.genome
check_genome "a module that uses itself" 1 30 self_use.genome "error:"
check_genome "modules that use each other" 1 30 mutual_use.genome "error:"

# --- files that are not genome files ------------------------------------------
mkdir -p adir.genome
check_genome "a directory given as the file" 1 30 adir.genome "it is a directory"
check_genome "a missing file" 1 30 no_such.genome "cannot read 'no_such.genome': no such file"
run "a missing file (emit --ast)" 1 30 emit no_such.genome --ast && expect_text "a missing file (emit --ast)" err.txt "no such file"
run "a missing file among good ones" 1 30 check empty.genome no_such.genome bom.genome
check_genome "a path through a file" 1 30 empty.genome/x.genome "cannot read"
check_genome "an empty file name" 1 30 "" "cannot read"
check_genome "/dev/null" 1 30 /dev/null "not a regular file"
check_genome "/dev/zero (endless)" 1 30 /dev/zero "not a regular file"
mkfifo fifo.genome 2>/dev/null && check_genome "a FIFO (would block)" 1 30 fifo.genome "not a regular file"
ln -sf loop2.genome loop1.genome && ln -sf loop1.genome loop2.genome
check_genome "a symlink loop" 1 30 loop1.genome "cannot read"
printf 'param a = 1;\n' >unreadable.genome && chmod 000 unreadable.genome
if ! [[ -r unreadable.genome ]]; then  # root can read anything
  check_genome "a file without read permission" 1 30 unreadable.genome "cannot read"
fi
chmod 644 unreadable.genome
printf 'param a = b;\n' >"$(printf 'odd \xff name.genome')"
check_genome "an error in a file whose name is not UTF-8" 1 30 "$(printf 'odd \xff name.genome')" "unknown name 'b'"
if [[ -r /proc/self/pagemap ]]; then  # st_size 0, but reads forever
  printf 'import "/proc/self/pagemap" as pm;\n' >proc_import.genome
  check_genome "importing an endless /proc file" 1 60 proc_import.genome "error:"
  check_genome "an endless /proc file" 1 60 /proc/self/pagemap "error:"
fi
printf 'import "adir.genome" as d;\nimport "no_such.genome" as n;\nimport "/dev/zero" as z;\nimport "random1.genome" as r;\nimport "fifo.genome" as f;\n' >bad_imports.genome
check_genome "imports of a directory, a missing file, a device, garbage and a FIFO" 1 30 bad_imports.genome "cannot find imported module"
printf 'import "self_import.genome" as me;\n' >self_import.genome
check_genome "a file that imports itself" 1 30 self_import.genome "import cycle"

# --- command-line problems: exit 2 --------------------------------------------
run "no arguments" 2 10
run "an unknown subcommand" 2 10 frobnicate empty.genome
run "an unknown option" 2 10 check --frobnicate empty.genome
run "an unknown global option" 2 10 --frobnicate
run "check without FILE" 2 10 check
run "emit without FILE" 2 10 emit --ast
run "emit without a stage" 2 10 emit empty.genome
run "emit with two stages" 2 10 emit empty.genome --ast --ir
run "a bad --diagnostics value" 2 10 check --diagnostics=xml empty.genome
run "a bad --color value" 2 10 check --color=sometimes empty.genome
run "a non-numeric --error-limit" 2 10 check --error-limit=many empty.genome
run "a negative --error-limit" 2 10 check --error-limit=-1 empty.genome
run "an option without its value" 2 10 check empty.genome --diagnostics
run "-I without a directory" 2 10 check empty.genome -I

# --- help and version: exit 0 -------------------------------------------------
run "--help" 0 10 --help && expect_text "--help" out.txt "check"
run "-h" 0 10 -h
run "--version" 0 10 --version && expect_text "--version" out.txt "sdsc"
for cmd in check emit run bench doc; do
  if "$SDSC" --help 2>/dev/null | grep -qE "^  $cmd( |$)"; then
    run "$cmd --help" 0 10 "$cmd" --help && expect_text "$cmd --help" out.txt "$cmd"
  fi
done
run "check --help" 0 10 check --help && expect_text "check --help" out.txt "FILE"
run "emit --help" 0 10 emit --help && expect_text "emit --help" out.txt "--ast"

# --- diagnostics=json on the hard cases ----------------------------------------
run "JSON for an error in a non-UTF-8 file" 1 30 check --diagnostics=json bad_utf8.genome
python3 -m json.tool out.txt >/dev/null 2>&1 || fail "JSON for an error in a non-UTF-8 file: not valid JSON"
run "JSON for several files" 1 30 check --diagnostics=json random1.genome no_such.genome nul.genome
python3 -m json.tool out.txt >/dev/null 2>&1 || fail "JSON for several files: not valid JSON"
run "JSON for a clean file" 0 30 check --diagnostics=json bom.genome
python3 -c "import json; d=json.load(open('out.txt')); assert d['errors'] == 0, d" 2>/dev/null ||
  fail "JSON for a clean file: expected {\"errors\": 0, ...}; got $(head -c 200 out.txt)"

echo "robustness: $cases cases, $failures failed"
((failures == 0))
