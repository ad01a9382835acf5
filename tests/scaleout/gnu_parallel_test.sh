#!/usr/bin/env bash
# docs/batch.md's GNU parallel example, as written there (only the shard count substituted: 2
# shards of 4 scans), run in a temporary folder holding scans/: each scan done exactly once
# across the shards, the merged summary complete, a second run skips everything; timed against
# the same study as one `handrig batch` (same run).
# Usage: gnu_parallel_test.sh HANDRIG_BIN SOURCE_DIR   (exit 77: skipped, the reason printed)
set -euo pipefail
HANDRIG="$(realpath "$1")"
SOURCE_DIR="$2"
source "$SOURCE_DIR/tests/scaleout/common.sh"
require_commands parallel

T="$(mktemp -d "${TMPDIR:-/tmp}/handrig-parallel.XXXXXX")"
trap 'cd /; rm -rf "$T"' EXIT
cd "$T"

block="$(doc_block '### GNU parallel, one host' 1)"
block="$(substitute "$block" '{}/4 ::: 0 1 2 3' '{}/2 ::: 0 1')"
[ "$(printf '%s\n' "$block" | wc -l)" -eq 2 ] || fail "docs/batch.md's GNU parallel block is not 2 lines: $block"
shards_command="$(printf '%s\n' "$block" | sed -n 1p)"
merge_command="$(printf '%s\n' "$block" | sed -n 2p)"
case "$shards_command" in "parallel handrig "*) ;; *) fail "not a parallel command: $shards_command" ;; esac
export PATH="$(dirname "$HANDRIG"):$PATH"  # the commands call `handrig`
export HOME="$T"                           # parallel keeps its state (~/.parallel) there

generate_scans scans
scans=(s1 s2 s3 s4)

mkdir warm
cp scans/s1.ply warm/
warm_up warm warm-out
t="$(now)"
handrig -q batch scans/ -o single/ --no-figures >/dev/null || fail "one handrig batch failed"
single_s="$(seconds_since "$t")"

t="$(now)"
bash -c "$shards_command" >shards.log 2>&1 || fail "$shards_command failed: $(cat shards.log)"
bash -c "$merge_command" >merge.log 2>&1 || fail "$merge_command failed: $(cat merge.log)"
parallel_s="$(seconds_since "$t")"

check_study out done "${scans[@]}"
for s in "${scans[@]}"; do
  [ "$(count_events "$s" done shards.log)" -eq 1 ] || fail "$s: not one 'done' line in parallel's output: $(cat shards.log)"
done
for i in 0 1; do
  grep -q "^{\"handrig_batch\":1,\"event\":\"end\",\"shard\":\"$i/2\",.*\"exit_status\":0" shards.log ||
    fail "no end line of shard $i/2: $(cat shards.log)"
done
grep -q '^{"handrig_batch":1,"event":"merge",.*"done":4,.*"exit_status":0' merge.log || fail "no merge line: $(cat merge.log)"
echo "parallel: 4 scans done once each across 2 shards, merged summary complete"

# Run again: nothing is redone.
bash -c "$shards_command" >again.log 2>&1 || fail "$shards_command (again) failed: $(cat again.log)"
bash -c "$merge_command" >>again.log 2>&1 || fail "$merge_command (again) failed: $(cat again.log)"
check_study out skipped "${scans[@]}"
for s in "${scans[@]}"; do
  [ "$(count_events "$s" skipped again.log)" -eq 1 ] || fail "$s: not one 'skipped' line in the second run: $(cat again.log)"
done
echo "parallel: run again, all 4 skipped"
echo "parallel: 4 scans, 2 shards: parallel + merge ${parallel_s} s; one handrig batch ${single_s} s (same run, --no-figures)"
echo "PASS"
