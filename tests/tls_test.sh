#!/usr/bin/env bash
# TLS end to end with certificates made here (make_certs.sh): a TLS
# hairsimd is reached by hairctl --tls-ca and not by plaintext or a client
# trusting another CA; with --tls-client-ca it takes only clients with a
# certificate its CA signed; and plaintext is refused off loopback.
# Usage: tls_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "tls: $*"; tail -n 20 "$work"/*.log 2>/dev/null || true; exit 1; }
"$here/make_certs.sh" "$work" localhost IP:127.0.0.1 || fail "could not make certificates"

# Starts hairsimd with flags $2... (output in $1); sets port once it listens.
start() {
  local log=$1
  shift
  "$hairsimd" --listen 127.0.0.1:0 --render-contexts 0 "$@" >"$log" 2>&1 &
  pids+=($!)
  port=
  for _ in $(seq 300); do
    port=$(sed -n 's/.*listening on .* (port \([0-9]*\)).*/\1/p' "$log")
    [ -n "$port" ] && return 0
    kill -0 "${pids[-1]}" 2>/dev/null || break
    sleep 0.1
  done
  fail "hairsimd $* did not start"
}
ctl() { timeout 30 "$hairctl" --server "127.0.0.1:$port" "$@"; }
refused() { if ctl "$@" health >"$work/out" 2>&1; then fail "accepted: $*"; fi; }

start "$work/tls.log" --tls-cert "$work/server.crt" --tls-key "$work/server.key"
ctl --tls-ca "$work/ca.crt" health | grep -q SERVING || fail "TLS health"
name=$(ctl --tls-ca "$work/ca.crt" create --preset straight-short --wisps 10)
ctl --tls-ca "$work/ca.crt" step "$name" --frames 2 >/dev/null || fail "TLS step"
refused                                   # plaintext to a TLS server
refused --tls-ca "$work/other-ca.crt"     # a CA that did not sign it
ctl --tls-ca "$work/ca.crt" --tls-server-name localhost health | grep -q SERVING ||
  fail "TLS health by name"

start "$work/mtls.log" --tls-cert "$work/server.crt" --tls-key "$work/server.key" \
  --tls-client-ca "$work/ca.crt"
refused --tls-ca "$work/ca.crt"           # no client certificate
ctl --tls-ca "$work/ca.crt" --tls-cert "$work/client.crt" --tls-key "$work/client.key" health |
  grep -q SERVING || fail "mTLS health"

# Plaintext off loopback, half a key pair, a file that is not PEM: each
# refused at start, naming the flag.
check_refused() {
  local want=$1
  shift
  if "$hairsimd" --render-contexts 0 "$@" >"$work/bad.log" 2>&1; then fail "started: $*"; fi
  grep -q -- "$want" "$work/bad.log" || fail "$*: $(cat "$work/bad.log")"
}
check_refused "plaintext only on loopback" --listen 0.0.0.0:0
check_refused "go together" --listen 127.0.0.1:0 --tls-cert "$work/server.crt"
check_refused "not PEM" --listen 127.0.0.1:0 --tls-cert "$work/server.ext" --tls-key "$work/server.key"
echo "tls: ok"
