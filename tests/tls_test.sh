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
test=tls
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
"$here/make_certs.sh" "$work" localhost IP:127.0.0.1 || fail "could not make certificates"

ctl() { timeout 30 "$hairctl" --server "127.0.0.1:$port" "$@"; }
refused() { if ctl "$@" health >"$work/out" 2>&1; then fail "accepted: $*"; fi; }

start "$work/tls.log" --listen 127.0.0.1:0 --render-contexts 0 --tls-cert "$work/server.crt" --tls-key "$work/server.key"
ctl --tls-ca "$work/ca.crt" health | grep -q SERVING || fail "TLS health"
grep -q "warning: TLS without --auth-tokens: every caller is one tenant" "$work/tls.log" ||
  fail "TLS without tenants is not said at start-up"
name=$(ctl --tls-ca "$work/ca.crt" create --preset straight-short --wisps 10)
ctl --tls-ca "$work/ca.crt" step "$name" --frames 2 >/dev/null || fail "TLS step"
refused                                   # plaintext to a TLS server
refused --tls-ca "$work/other-ca.crt"     # a CA that did not sign it
ctl --tls-ca "$work/ca.crt" --tls-server-name localhost health | grep -q SERVING ||
  fail "TLS health by name"

start "$work/mtls.log" --listen 127.0.0.1:0 --render-contexts 0 --tls-cert "$work/server.crt" --tls-key "$work/server.key" \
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
