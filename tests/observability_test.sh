#!/usr/bin/env bash
# What an operator sees: hairsimd --metrics-listen serves Prometheus metrics
# that promtool accepts, with calls by method and code, latency, bytes
# sent, sessions and nodes by tenant, step stages, render passes and the
# render queue; --log-format json writes one JSON line a call (method,
# session, tenant, code, ms, peer) and never a token.
# Usage: observability_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
test=observability
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
command -v promtool >/dev/null || fail "promtool is not installed (scripts/setup installs prometheus)"
token=obs-token-5e1d
echo "$(sha $token) salon-a 4" >"$work/tokens"
# The metrics port: a free one from a few random tries.
for _ in 1 2 3 4 5; do
  mport=$(( 30000 + RANDOM % 20000 ))
  if start "$work/server.log" --listen 127.0.0.1:0 --render-contexts 1 --auth-tokens "$work/tokens" \
      --metrics-listen "127.0.0.1:$mport" --log-format json 2>/dev/null; then break; fi
done
ctl() { HAIRSIM_TOKEN=$token timeout 60 "$hairctl" --server "127.0.0.1:$port" "$@"; }
name=$(ctl create --preset straight-short --wisps 12)
ctl step "$name" --frames 3 >/dev/null
ctl render "$name" -o "$work/frame.png" --width 64 --height 48 >/dev/null
if ctl get sessions/none >/dev/null 2>&1; then fail "get of a missing session succeeded"; fi
ctl health >/dev/null

metrics() {
  python3 -c "import urllib.request,sys; sys.stdout.write(urllib.request.urlopen('http://127.0.0.1:$mport/metrics', timeout=10).read().decode())"
}
metrics >"$work/metrics.txt" || fail "no /metrics"
promtool check metrics <"$work/metrics.txt" >"$work/promtool.log" 2>&1 ||
  fail "promtool: $(cat "$work/promtool.log")"
have() { grep -qE "$1" "$work/metrics.txt" || fail "metrics lack $1"; }
have '^hairsim_calls_total\{code="NOT_FOUND",method="/hairsim.v1.HairSimulation/GetSession"\} 1$'
have '^hairsim_calls_total\{code="OK",method="/hairsim.v1.HairSimulation/StepSession"\} 1$'
have '^hairsim_call_seconds_count\{method="/hairsim.v1.HairSimulation/RenderFrame"\} 1$'
have '^hairsim_sent_bytes_total\{method="/hairsim.v1.HairSimulation/RenderFrame"\} [1-9]'
have '^hairsim_sessions\{tenant="salon-a"\} 1$'
have '^hairsim_nodes\{tenant="salon-a"\} [1-9]'
have '^hairsim_step_stage_seconds_count\{stage="hair_collision"\} 3$'
have '^hairsim_render_pass_seconds_count\{pass="hair"\} 1$'
have '^hairsim_render_queue_seconds_count 1$'
grep -q "Health" "$work/metrics.txt" && fail "health checks are counted as calls"

# The log: a JSON line a call, with its parts; health not logged; no token.
python3 - "$work/server.log" "$name" <<'PY' || fail "log lines"
import json, sys
calls = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
methods = [c["method"].rsplit("/", 1)[1] for c in calls]
assert methods == ["CreateSession", "StepSession", "RenderFrame", "GetSession"], methods
for c in calls:
    assert set(c) == {"method", "session", "tenant", "code", "ms", "peer"}, c
    assert c["tenant"] == "salon-a" and c["peer"].startswith("ipv4:127.0.0.1:"), c
assert calls[1]["session"] == sys.argv[2] and calls[3]["code"] == "NOT_FOUND", calls
PY
grep -q "$token" "$work/server.log" && fail "the token reached the log"
echo "observability: ok"
