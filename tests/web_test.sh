#!/usr/bin/env bash
# The salon in a real browser: hairsimd and the gateway on loopback ports
# the kernel picks, a plain Connect JSON call with curl (no generated
# client), then client/web/test/salon.test.mjs driving headless chromium.
# Its screenshots land in OUT. Usage: web_test.sh HAIRSIMD GATEWAY_JS OUT
set -euo pipefail
hairsimd=$1
gateway=$2
out=$3
test=web
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
mkdir -p "$out"

start "$work/server.log" --listen 127.0.0.1:0 --pod web --render-contexts 2
upstream=$port

node "$gateway" --listen 127.0.0.1:0 --upstream "http://127.0.0.1:$upstream" >"$work/gateway.log" 2>&1 &
pids+=($!)
url=
for _ in $(seq 100); do
  url=$(sed -n 's/.*listening on \(http:[^ ]*\) .*/\1/p' "$work/gateway.log")
  [ -n "$url" ] && break
  sleep 0.1
done
[ -n "$url" ] || fail "the gateway did not start"

# Connect's JSON protocol, as a shell would speak it.
reply=$(curl -sS --max-time 20 -H 'Content-Type: application/json' -d '{}' \
  "${url}hairsim.v1.HairSimulation/ListSessions")
[ "$reply" = '{}' ] || fail "ListSessions over Connect JSON gave '$reply', not {}"
# An error keeps hairsimd's code and message, as Connect's JSON error.
code=$(curl -sS --max-time 20 -o "$work/err.json" -w '%{http_code}' -H 'Content-Type: application/json' \
  -d '{"name":"sessions/web.nope"}' "${url}hairsim.v1.HairSimulation/GetSession")
[ "$code" = 404 ] || fail "GetSession of a missing session: HTTP $code, not 404"
grep -q '"code":"not_found"' "$work/err.json" || fail "error body $(cat "$work/err.json")"
grep -q 'web.nope' "$work/err.json" || fail "error body does not name the session: $(cat "$work/err.json")"
# The page, and nothing else, is served.
curl -sS --max-time 20 "$url" | grep -q '<title>hairsim salon</title>' || fail "no page at $url"
[ "$(curl -s --path-as-is -o /dev/null -w '%{http_code}' "${url}../../etc/passwd")" = 404 ] || fail "served a path outside the page"

timeout 280 node "$(dirname "$0")/../client/web/test/salon.test.mjs" "$url" "$out" ||
  fail "the browser test failed"
