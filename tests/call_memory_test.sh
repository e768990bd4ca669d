#!/usr/bin/env bash
# What a refused call costs hairsimd --auth-tokens, read from its peak
# memory (VmHWM). A CreateJob of 16 MiB of empty camera_path entries (8
# million of them, hundreds of megabytes once decoded) with no token and
# with a wrong one: UNAUTHENTICATED, and the peak rises less than 64 MiB
# (the token is checked on the headers, before the message is read). A
# 40 MB .data of a million three-point strands, far more than a session
# may hold: RESOURCE_EXHAUSTED naming the limit, and the peak rises less
# than 4 times the file (its counts are checked before the wisps are
# allocated). Health stays open. Twelve figure-5 sessions stepped and
# deleted: within the next housekeeping pass the server's resident memory
# (VmRSS) is back within 40% of what they took. Usage:
# call_memory_test.sh HAIRSIMD HAIRCTL FLOOD
set -euo pipefail
hairsimd=$1
hairctl=$2
flood=$3
test=call_memory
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

python3 - "$work/many.data" <<'PY'
import struct, sys
n = 1000000
body = bytearray(struct.pack("<i", n))
for i in range(n):
    x, z = (i % 1000) * 3e-4, (i // 1000) * 3e-4
    body += struct.pack("<i9f", 3, x, 0.1, z, x, 0.05, z, x, 0.0, z)
open(sys.argv[1], "wb").write(body)
PY
size_mib=$(($(stat -c %s "$work/many.data") >> 20))
before=$(peak_kib)
if HAIRSIM_TOKEN=token-of-salon-a-3f9c timeout 120 "$hairctl" --server "$addr" create \
  --groom-file "$work/many.data" 2>"$work/err"; then
  fail "a million-strand groom was accepted"
fi
grep -q "RESOURCE_EXHAUSTED: groom.file: .* strand points .* exceed 4000000" "$work/err" ||
  fail "the oversized groom's error: $(cat "$work/err")"
rise=$((($(peak_kib) - before) / 1024))
echo "a refused ${size_mib} MiB groom file raised the peak by $rise MiB"
[ "$rise" -lt $((4 * size_mib)) ] || fail "a refused ${size_mib} MiB groom raised the peak by $rise MiB"

rss_kib() { awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status"; }
echo "$(sha token-of-salon-b-11aa) salon-b 12" >>"$work/tokens"
kill -HUP "$pid"
sleep 0.5
as_b() { HAIRSIM_TOKEN=token-of-salon-b-11aa timeout 60 "$hairctl" --server "$addr" "$@"; }
idle=$(rss_kib)
names=()
for _ in $(seq 12); do names+=("$(as_b create --preset figure5)"); done
for n in "${names[@]}"; do as_b step "$n" --frames 5 >/dev/null; done
loaded=$(rss_kib)
for n in "${names[@]}"; do as_b delete "$n" >/dev/null; done
sleep 6
after=$(rss_kib)
echo "resident: idle $((idle / 1024)) MiB, 12 sessions $((loaded / 1024)) MiB, deleted $((after / 1024)) MiB"
[ $((after - idle)) -lt $(((loaded - idle) * 4 / 10)) ] ||
  fail "deleted sessions' memory stayed: idle $idle KiB, loaded $loaded, after $after"
echo "call_memory: ok"
