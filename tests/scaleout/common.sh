# Shared by the scale-out tests (sourced): skipping with a reason, failing with a message, the
# code blocks of docs/batch.md, the study's scans, and the checks on a study's outputs.
# Usage: source common.sh; needs $HANDRIG (the binary) and $SOURCE_DIR (the repository).

# ctest's SKIP_RETURN_CODE; under HANDRIG_REQUIRE_SCALEOUT=1 (CI) a skip is a failure.
skip() {
  if [ "${HANDRIG_REQUIRE_SCALEOUT:-0}" = 1 ]; then
    echo "FAIL (HANDRIG_REQUIRE_SCALEOUT=1, would skip): $*" >&2
    exit 1
  fi
  echo "SKIP: $*"
  exit 77
}

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

require_commands() {
  local missing=()
  for c in "$@"; do command -v "$c" >/dev/null 2>&1 || missing+=("$c"); done
  [ "${#missing[@]}" -eq 0 ] || skip "not installed: ${missing[*]} (tools/setup.sh installs them)"
}

now() { date +%s.%N; }
seconds_since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }

# The code block number $2 (1-based, ``` fenced) after the heading line $1 of docs/batch.md.
doc_block() {
  awk -v heading="$1" -v want="$2" '
    $0 == heading { found = 1; next }
    found && !inside && /^#+ / { exit }
    found && /^```/ { if (inside) { inside = 0; if (n == want) exit } else { inside = 1; n++ }; next }
    found && inside && n == want { print }' "$SOURCE_DIR/docs/batch.md"
}

# Replaces the literal text $2 by $3 in $1, failing when docs/batch.md no longer contains it.
substitute() {
  local text="$1" from="$2" to="$3"
  case "$text" in *"$from"*) ;; *) fail "docs/batch.md's example no longer contains '$from': update the test" ;; esac
  printf '%s' "${text//"$from"/"$to"}"
}

# Generates the study's 4 scans into $1 (20k vertices each: seconds, not minutes).
generate_scans() {
  mkdir -p "$1"
  for seed in 1 2 3 4; do
    "$HANDRIG" -q generate -o "$1/s$seed.ply" --vertices 20000 --seed "$seed" >/dev/null ||
      fail "handrig generate failed"
  done
}

# One scan through `handrig batch` before anything is timed: Mesa's shader cache (in $HOME) is
# then as warm for the single run as for the shards after it.
warm_up() {
  "$HANDRIG" -q batch "$1" -o "$2" --no-figures >/dev/null 2>&1 || fail "handrig batch (warm-up) failed"
}

# FNV-1a of a name modulo N, as `handrig batch --shard` computes it (bash integers wrap like
# uint64_t; the modulo is taken as unsigned).
shard_of() {
  local name="$1" n="$2" h=1469598103934665603 i c
  for ((i = 0; i < ${#name}; i++)); do
    printf -v c '%d' "'${name:i:1}"
    h=$(((h ^ c) * 1099511628211))
  done
  echo $((((((h >> 1) & 0x7FFFFFFFFFFFFFFF) % n) * 2 + (h & 1)) % n))
}

# The JSON event lines (docs/batch.md) of logs $@ with status $STATUS for scan $NAME: a count.
count_events() {
  local name="$1" status="$2"
  shift 2
  cat "$@" | grep -c "^{\"handrig_batch\":1,\"event\":\"scan\",.*\"name\":\"$name\",\"status\":\"$status\"" || true
}

# The status of scan $2 in summary $1 (.json or .csv; read from the .csv: name,status,reason,...).
summary_status() {
  local csv="${1%.json}"
  awk -F, -v name="$2" '$1 == name { print $2 }' "${csv%.csv}.csv"
}

# Checks a finished study in $1 (OUT_DIR) of scans $2...: every scan in exactly one shard
# summary, with status $WANT (done|skipped); the merged summary lists each once.
check_study() {
  local out="$1" want="$2"
  shift 2
  local shards=("$out"/summary-shard-*-of-*.json)
  [ -f "$out/summary.json" ] || fail "no merged summary $out/summary.json"
  for name in "$@"; do
    local seen=0
    for s in "${shards[@]}"; do
      local st
      st="$(summary_status "$s" "$name")"
      [ -z "$st" ] && continue
      seen=$((seen + 1))
      [ "$st" = "$want" ] || fail "$name is '$st' in $s, want '$want'"
    done
    [ "$seen" -eq 1 ] || fail "$name is in $seen shard summaries, want exactly 1"
    [ "$(summary_status "$out/summary.json" "$name")" = "$want" ] ||
      fail "$name is not '$want' in the merged summary: $(cat "$out/summary.json")"
    [ -f "$out/$name.glb" ] && [ -f "$out/$name.json" ] || fail "$name: no model or report in $out"
  done
  local rows
  rows="$(($(wc -l <"$out/summary.csv") - 1))"
  [ "$rows" -eq "$#" ] || fail "the merged summary has $rows scans, want $#"
}
