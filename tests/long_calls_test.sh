#!/usr/bin/env bash
# Calls that hold a server thread as long as the client likes. Two groom
# uploads that stall after their first chunk hold both import slots; with
# --upload-idle-timeout 2 they are dropped, and a real upload then
# imports. A tenant may follow at most 8 jobs' frames at once: the 9th
# follower is RESOURCE_EXHAUSTED naming the limit, while health and
# other calls are answered. Usage: long_calls_test.sh HAIRSIMD HAIRCTL FLOOD
set -euo pipefail
hairsimd=$1
hairctl=$2
flood=$3
test=long_calls
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
echo "$(sha tok-a) salon-a 8" >"$work/tokens"
start "$work/server.log" --listen 127.0.0.1:0 --render-contexts 1 --auth-tokens "$work/tokens" \
  --upload-idle-timeout 2
addr=127.0.0.1:$port
ctl() { HAIRSIM_TOKEN=tok-a timeout 60 "$hairctl" --server "$addr" "$@"; }
python3 "$(dirname "$0")/make_capture.py" hair fringe 50 0.001 x "$work/fringe.hair"

# Both slots held by stalled uploads; dropped after 2 s of quiet.
stalls=()
for k in 1 2; do
  "$flood" "$addr" --stall-upload 5 tok-a >"$work/stall-$k.txt" 2>&1 &
  stalls+=($!)
done
sleep 0.5
if ctl create --groom-file "$work/fringe.hair" 2>"$work/err"; then
  fail "an upload found a slot while two stalled uploads held them"
fi
grep -q "RESOURCE_EXHAUSTED: groom.file: 2 uploads or imports are in progress" "$work/err" ||
  fail "an upload with the slots held: $(cat "$work/err")"
sleep 3
name=$(ctl create --groom-file "$work/fringe.hair" 2>/dev/null) ||
  fail "the stalled uploads still hold the slots after the idle timeout"
for p in "${stalls[@]}"; do wait "$p"; done
for k in 1 2; do
  grep -q "^CANCELLED" "$work/stall-$k.txt" || fail "stalled upload $k: $(cat "$work/stall-$k.txt")"
done

# Eight followers of a long shot; the ninth is refused; health answers.
cat >"$work/long.yaml" <<'YAML'
session: {groom: {preset: straight-short, wisp_count: 10, strands_per_wisp: 4}}
frames: 100000
render: {width: 32, height: 24}
YAML
job=$(ctl batch "$work/long.yaml" --no-wait 2>/dev/null)
followers=()
for k in $(seq 8); do
  ctl job-frames "$job" -o "$work/f$k" --follow >/dev/null 2>&1 &
  followers+=($!)
done
sleep 1
if ctl job-frames "$job" -o "$work/f9" --follow 2>"$work/err"; then fail "a 9th follower was let in"; fi
grep -q "RESOURCE_EXHAUSTED: follow: 8 followed job frames and uploads are open for this tenant, at most 8" \
  "$work/err" || fail "the 9th follower: $(cat "$work/err")"
[ "$(timeout 10 "$hairctl" --server "$addr" health)" = SERVING ] || fail "health with 8 followers"
ctl get "$name" >/dev/null || fail "a call with 8 followers"
ctl cancel-job "$job" >/dev/null
for p in "${followers[@]}"; do wait "$p" || true; done
echo "long_calls: ok"
