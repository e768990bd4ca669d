#!/usr/bin/env bash
# Load: 16 concurrent clients of mixed calls for SECONDS against a real
# hairsimd with a tenant (tests/load.cc): no failure beyond documented
# refusals, and the server's memory back near where it started once every
# session is deleted. Usage: load_test.sh HAIRSIMD HAIRCTL LOAD SECONDS
set -euo pipefail
hairsimd=$1
hairctl=$2
load=$3
seconds=$4
test=load
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
echo "$(sha load-token) load 1000" >"$work/tokens"
start "$work/server.log" --listen 127.0.0.1:0 --render-contexts 2 --threads 1 \
  --auth-tokens "$work/tokens" --max-sessions 200
rss() { awk '/^VmRSS/ {print $2}' "/proc/$pid/status"; }
# Warm up (the renderer's first frames, the allocator) before the baseline.
"$load" --server "127.0.0.1:$port" --clients 2 --seconds 2 --token load-token >/dev/null ||
  fail "warm-up"
before=$(rss)
"$load" --server "127.0.0.1:$port" --clients 16 --seconds "$seconds" --token load-token \
  | tee "$work/report.txt" || fail "load: $(cat "$work/report.txt")"
sleep 1
left=$(HAIRSIM_TOKEN=load-token "$hairctl" --server "127.0.0.1:$port" --json list |
  grep -c '"name"' || true)
[ "$left" -eq 0 ] || fail "$left sessions left after every client deleted its own"
after=$(rss)
echo "load: RSS ${before} kB before, ${after} kB after"
# Near its start: within 1.5x + 150 MB (the allocator keeps some of what
# it was given back).
[ "$after" -le $(( before * 3 / 2 + 150000 )) ] || fail "RSS ${before} kB -> ${after} kB"
echo "load: ok"
