#!/usr/bin/env bash
# `sdsc emit --ir/--llvm/--asm` and `sdsc bench` on every example: the LLVM IR
# re-verifies with LLVM's own verifier at -O0 and -O2, the assembly defines
# the kernel, and bench prints the spec's JSON keys with agreeing engines.
set -euo pipefail
SDSC=$1
WORK=$2
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$WORK"
OPT=$(command -v opt-19 || echo /usr/lib/llvm-19/bin/opt)
fail() { echo "FAIL: $*"; exit 1; }
for g in "$ROOT"/examples/*.genome; do
  name=$(basename "$g" .genome)
  "$SDSC" emit "$g" --ir > "$WORK/$name.ir" || fail "emit --ir $name"
  grep -q "^kernel $name " "$WORK/$name.ir" || fail "emit --ir $name has no kernel header"
  for o in 0 2; do
    "$SDSC" emit "$g" --llvm -O $o > "$WORK/$name.O$o.ll" || fail "emit --llvm -O$o $name"
    "$OPT" -passes=verify -disable-output "$WORK/$name.O$o.ll" || fail "LLVM IR of $name at -O$o does not verify"
    grep -q "define void @sds_kernel(" "$WORK/$name.O$o.ll" || fail "no sds_kernel in $name -O$o"
  done
  "$SDSC" emit "$g" --asm > "$WORK/$name.s" || fail "emit --asm $name"
  grep -q "^sds_kernel:" "$WORK/$name.s" || fail "assembly of $name does not define sds_kernel"
  "$SDSC" bench "$g" --cells 3000 --seconds 0.01 --json > "$WORK/$name.json" || fail "bench $name"
  python3 - "$WORK/$name.json" <<'PY' || fail "bench --json of $name"
import json, sys
j = json.load(open(sys.argv[1]))
for key in ("compile_ms", "interpreter_cells_per_s", "jit_o0_cells_per_s", "jit_cells_per_s"):
    assert key in j and j[key] > 0, key
assert j["max_rel_diff"] <= 1e-12, j["max_rel_diff"]
PY
done
# A genome with errors: emit and bench exit 1 with diagnostics, never 4.
printf 'gene g { when Bicod > 0.3; }\n' > "$WORK/bad.genome"
for cmd in "emit $WORK/bad.genome --ir" "emit $WORK/bad.genome --llvm" "bench $WORK/bad.genome"; do
  set +e
  $SDSC $cmd > /dev/null 2> "$WORK/bad.err"
  rc=$?
  set -e
  [[ $rc -eq 1 ]] || fail "sdsc $cmd exited $rc, expected 1"
  grep -q "unknown name 'Bicod'" "$WORK/bad.err" || fail "sdsc $cmd: no diagnostic"
done
echo "emit and bench: ok"
