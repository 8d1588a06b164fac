#!/usr/bin/env bash
# Builds the front-end libFuzzer target with clang-19 (ASan + UBSan) into
# build-fuzz/ and fuzzes for SECONDS (default 600) on one core.
#   scripts/fuzz.sh [SECONDS] [extra libFuzzer flags...]
# The seed corpus is every genome in tests/, examples/ and stdlib/, plus
# tests/fuzz/seeds/ and tests/fuzz/regressions/; the corpus grows in
# tests/fuzz/corpus-run/ (not committed) and is reused by the next run.
# Findings (crash-*, leak-*, timeout-*, oom-*) land in build-fuzz/findings/;
# minimise one with
#   build-fuzz/tests/fuzz/fuzz_frontend -minimize_crash=1 -runs=10000 FILE
# and save it under tests/fuzz/regressions/ once fixed.
# Environment: SDS_FUZZ_BUILD_JOBS (default 2), SDS_FUZZ_MAX_LEN (default 4096),
# SDS_FUZZ_TIMEOUT (seconds per input, default 30),
# SDS_FUZZ_FORK=1 to keep going after a finding (libFuzzer -fork=1 -ignore_*).
# Not part of the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
build=build-fuzz
CC=clang-19 CXX=clang++-19 cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSDS_FUZZ=ON -DSDS_BUILD_TESTS=ON >/dev/null
ninja -C "$build" -j"${SDS_FUZZ_BUILD_JOBS:-2}" fuzz_frontend

seed=$build/fuzz-seed
corpus=tests/fuzz/corpus-run
findings=$build/findings
rm -rf "$seed"
mkdir -p "$seed" "$corpus" "$findings"
i=0
while IFS= read -r -d '' f; do
  cp "$f" "$seed/$(printf '%04d' $i)-$(basename "$f")"
  i=$((i + 1))
done < <(find tests examples stdlib -name '*.genome' -not -path 'tests/fuzz/corpus-run/*' -not -path 'tests/fuzz/regressions/*' -print0 | sort -z)
cp tests/fuzz/seeds/* "$seed"/
# Not the regressions named hang-*: they sit at the checker's limits and take
# seconds each under ASan, so mutating them costs more than it finds (the
# fuzz/replay CTest still runs them).
find tests/fuzz/regressions -type f -not -name 'hang-*' -exec cp {} "$seed"/ \;
echo "fuzz.sh: $(ls "$seed" | wc -l) seed inputs, corpus $(ls "$corpus" | wc -l) inputs, ${seconds}s"

# -timeout: the slowest legitimate inputs (the regressions that hit the sema
# limits) take ~2 s under ASan, several times that on a loaded machine.
flags=(-dict=tests/fuzz/genome.dict -max_len="${SDS_FUZZ_MAX_LEN:-4096}" -timeout="${SDS_FUZZ_TIMEOUT:-30}" -rss_limit_mb=2560
       -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$findings/")
if [[ "${SDS_FUZZ_FORK:-0}" == 1 ]]; then
  flags+=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
fi
# No use-after-return fake stacks (they made every input pay for a fresh
# thread stack); a smaller quarantine keeps page faults down.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:detect_stack_use_after_return=0:quarantine_size_mb=32}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
"$build/tests/fuzz/fuzz_frontend" "${flags[@]}" "$@" "$corpus" "$seed" 2>&1 | tee "$build/fuzz.log" || status=$?
echo "fuzz.sh: corpus now $(ls "$corpus" | wc -l) inputs; findings: $(ls "$findings" | wc -l) (in $findings)"
exit "$status"
