#!/usr/bin/env bash
# Runs fuzz target $1 on a copy of corpus $2 for $3 seconds (its inputs,
# then new ones), and prints what it ran: executions and corpus size.
# Exits non-zero on a crash, a leak, a timeout (10 s an input) or an input
# that needs more than 2 GB.
set -euo pipefail
target=$1
corpus=$2
seconds=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$corpus" "$work/corpus"
"$target" "$work/corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -malloc_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/" 2>"$work/log" || {
  tail -n 40 "$work/log"
  # The input itself, so that a failure seen only in CI can be replayed.
  for f in "$work"/crash-* "$work"/timeout-* "$work"/leak-* "$work"/oom-*; do
    [ -e "$f" ] && echo "$(basename "$f") as base64: $(base64 -w0 "$f")"
  done
  exit 1
}
grep -E "stat::number_of_executed_units|stat::new_units_added" "$work/log" || true
echo "$(basename "$target"): $(ls "$work/corpus" | wc -l) inputs in the corpus after the run"
