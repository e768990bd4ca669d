#!/usr/bin/env bash
# What a caller without a token costs: hairsimd --auth-tokens sent a
# CreateJob of 16 MiB of empty camera_path entries (8 million of them,
# hundreds of megabytes once decoded) with no token and with a wrong one.
# Each is answered UNAUTHENTICATED and the server's peak memory rises by
# less than 64 MiB: the token is checked on the headers, before the
# message is read. Health stays open. Usage: auth_memory_test.sh HAIRSIMD
# HAIRCTL FLOOD
set -euo pipefail
hairsimd=$1
hairctl=$2
flood=$3
test=auth_memory
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
echo "$(sha token-of-salon-a-3f9c) salon-a 3" >"$work/tokens"
start "$work/server.log" --listen 127.0.0.1:0 --render-contexts 0 --auth-tokens "$work/tokens"
addr=127.0.0.1:$port
peak_kib() { awk '/^VmHWM:/ { print $2 }' "/proc/$pid/status"; }
[ "$(timeout 30 "$hairctl" --server "$addr" health)" = SERVING ] || fail "health needs no token"
before=$(peak_kib)
for token in "" wrong-token; do
  answer=$(timeout 120 "$flood" "$addr" 16 $token)
  case "$answer" in
    UNAUTHENTICATED:*authorization*) ;;
    *) fail "a 16 MiB CreateJob with token '$token' was answered: $answer" ;;
  esac
done
after=$(peak_kib)
rise=$(((after - before) / 1024))
echo "peak memory before $((before / 1024)) MiB, after two unauthenticated 16 MiB calls $((after / 1024)) MiB"
[ "$rise" -lt 64 ] || fail "unauthenticated calls raised the peak by $rise MiB"
[ "$(timeout 30 "$hairctl" --server "$addr" health)" = SERVING ] || fail "not serving after the calls"
echo "auth_memory: ok"
