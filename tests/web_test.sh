#!/usr/bin/env bash
# The salon in a real browser: hairsimd and the gateway on loopback ports
# the kernel picks, a plain Connect JSON call with curl (no generated
# client), then client/web/test/salon.test.mjs driving headless chromium.
# Its screenshots land in OUT. Then the gateway over TLS both ways in front
# of a hairsimd with tenants: the caller's token passes through, and a
# tenant sees only its own sessions. Usage: web_test.sh HAIRSIMD GATEWAY_JS OUT
set -euo pipefail
hairsimd=$1
gateway=$2
out=$3
test=web
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
mkdir -p "$out"

mkdir -p "$work/state"
start "$work/server.log" --listen 127.0.0.1:0 --pod web --render-contexts 2 --state-dir "$work/state"
upstream=$port
# What the browser test runs to crash hairsimd (SIGKILL) and start it again
# on the same port and state: the page must reconnect to the same session.
cat >"$work/restart" <<EOF
#!/usr/bin/env bash
kill -9 $pid
for _ in \$(seq 50); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
"$hairsimd" --listen 127.0.0.1:$port --pod web --render-contexts 2 --state-dir "$work/state" \\
  >"$work/restarted.log" 2>&1 &
echo \$! >"$work/restarted.pid"
for _ in \$(seq 100); do grep -q "listening on" "$work/restarted.log" && exit 0; sleep 0.1; done
echo "hairsimd did not restart"; exit 1
EOF
chmod +x "$work/restart"
trap 'kill -9 "$(cat "$work/restarted.pid" 2>/dev/null)" 2>/dev/null || true; cleanup' EXIT

# Starts the gateway with flags $2... (its output in $1); sets url.
gateway() {
  local log=$1
  shift
  node "$gateway" "$@" >"$log" 2>&1 &
  pids+=($!)
  url=$(await_log "$log" "$!" 's/.*listening on \(https\{0,1\}:[^ ]*\) .*/\1/p' 100)
  [ -n "$url" ] || fail "the gateway $* did not start"
}

# A bad command line: exit 2 and the flag named.
if node "$gateway" --upstream "ftp://x" >"$work/bad.log" 2>&1; then fail "gateway took --upstream ftp://x"; fi
grep -q -- "--upstream: 'ftp://x'" "$work/bad.log" || fail "bad flag: $(cat "$work/bad.log")"
if node "$gateway" --bogus=1 >"$work/bad.log" 2>&1; then fail "gateway took --bogus"; fi
grep -q -- "unknown flag '--bogus'" "$work/bad.log" || fail "bad flag: $(cat "$work/bad.log")"

gateway "$work/gateway.log" --listen 127.0.0.1:0 --upstream "http://127.0.0.1:$upstream"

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
curl -sS --max-time 20 -o "$work/page.html" "$url" || fail "no page at $url"
grep -q '<title>hairsim salon</title>' "$work/page.html" || fail "no salon page at $url"
[ "$(curl -s --path-as-is -o /dev/null -w '%{http_code}' "${url}../../etc/passwd")" = 404 ] || fail "served a path outside the page"

timeout 280 node "$(dirname "$0")/../client/web/test/salon.test.mjs" "$url" "$out" "$work/restart" ||
  fail "the browser test failed"

# Trust: TLS from the browser to the gateway and from the gateway to
# hairsimd, and tenants' tokens passed through.
"$(dirname "$0")/make_certs.sh" "$work" localhost IP:127.0.0.1
tok_a=token-of-salon-a-51c2
tok_b=token-of-salon-b-90ee
{
  echo "$(sha $tok_a) salon-a 4"
  echo "$(sha $tok_b) salon-b 4"
} >"$work/tokens"
start "$work/secure.log" --listen 127.0.0.1:0 --pod secure --render-contexts 0 \
  --tls-cert "$work/server.crt" --tls-key "$work/server.key" --auth-tokens "$work/tokens"
gateway "$work/secure-gateway.log" --listen 127.0.0.1:0 --upstream "https://127.0.0.1:$port" \
  --upstream-ca "$work/ca.crt" --tls-cert "$work/server.crt" --tls-key "$work/server.key"
[[ "$url" == https://* ]] || fail "the TLS gateway serves $url"
# Calls method $2 with JSON $3 as token $1 ("" for none); the reply in
# $work/reply, the HTTP status on stdout.
as() {
  curl -sS --max-time 20 --cacert "$work/ca.crt" -o "$work/reply" -w '%{http_code}' \
    -H 'Content-Type: application/json' ${1:+-H "Authorization: Bearer $1"} -d "$3" \
    "${url}hairsim.v1.HairSimulation/$2"
}
[ "$(as "" ListSessions '{}')" = 401 ] || fail "no token: $(cat "$work/reply")"
grep -q '"code":"unauthenticated"' "$work/reply" || fail "no token: $(cat "$work/reply")"
[ "$(as $tok_a CreateSession '{"groom":{"preset":"straight-short","wispCount":4}}')" = 200 ] ||
  fail "salon-a create: $(cat "$work/reply")"
a=$(sed -n 's/.*"name":"\(sessions\/[^"]*\)".*/\1/p' "$work/reply")
[ -n "$a" ] || fail "no session name in $(cat "$work/reply")"
[ "$(as $tok_a GetSession "{\"name\":\"$a\"}")" = 200 ] || fail "salon-a get: $(cat "$work/reply")"
[ "$(as $tok_b GetSession "{\"name\":\"$a\"}")" = 404 ] || fail "salon-b saw salon-a's session"
[ "$(as $tok_b ListSessions '{}')" = 200 ] && [ "$(cat "$work/reply")" = '{}' ] ||
  fail "salon-b lists $(cat "$work/reply")"
# A client stream (UploadGroom, HTTP/2) through the TLS gateway: a PLY
# exported from salon-a's session makes a new one.
[ "$(as $tok_a ExportStrands "{\"name\":\"$a\",\"format\":\"HAIR_FILE_FORMAT_PLY\"}")" = 200 ] ||
  fail "salon-a export: $(head -c 300 "$work/reply")"
sed -n 's/.*"file":"\([^"]*\)".*/\1/p' "$work/reply" | base64 -d >"$work/exported.ply"
uploaded=$(node "$(dirname "$gateway")/upload-check.js" "$url" "$work/ca.crt" $tok_a "$work/exported.ply") ||
  fail "UploadGroom through the gateway failed: $uploaded"
[ "$(as $tok_a GetSession "{\"name\":\"$uploaded\"}")" = 200 ] ||
  fail "the uploaded session is not salon-a's: $(cat "$work/reply")"
# Plain HTTP to the TLS gateway is refused.
if curl -s --max-time 5 -o /dev/null "http://${url#https://}"; then fail "the TLS gateway spoke plain HTTP"; fi
echo "web: all checks passed"
