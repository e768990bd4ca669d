#!/usr/bin/env bash
# Sessions that survive a crash: hairsimd --state-dir takes the same calls
# as a twin without one (sessions with water, fixative and its bonds, wind,
# a turned head, of two tenants), is killed with SIGKILL and started
# again; every session must come back under its name and tenant with the
# twin's bits, and step on to the twin's bits. A file that fails its checks
# is moved aside and the rest load; deleting a session deletes its file.
# Usage: durability_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
test=durability
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
printf '%s salon-a 8\n%s salon-b 8\n' "$(sha tok-a)" "$(sha tok-b)" >"$work/tokens"

common=(--listen 127.0.0.1:0 --render-contexts 0 --pod pod-0 --auth-tokens "$work/tokens")
mkdir "$work/state"
start "$work/kept.log" "${common[@]}" --state-dir "$work/state"
kept=$port
kept_pid=$pid
start "$work/twin.log" "${common[@]}"
twin=$port

# The same calls on both servers.
both() {
  local tok=$1
  shift
  for p in $kept $twin; do
    HAIRSIM_TOKEN=$tok timeout 60 "$hairctl" --server "127.0.0.1:$p" "$@" >/dev/null ||
      fail "$* on port $p"
  done
}
both tok-a create --preset curly-medium --wisps 60 --id wet
both tok-a apply water sessions/pod-0.salon-a.wet --region section:fringe
both tok-a apply fixative sessions/pod-0.salon-a.wet --region all --strength 0.8
both tok-a env sessions/pod-0.salon-a.wet --wind-speed 5 --gusts 0.5
both tok-a step sessions/pod-0.salon-a.wet --frames 12
both tok-b create --preset straight-long --wisps 40 --id turned
both tok-b head sessions/pod-0.salon-b.turned --axis 0,1,0 --angle 0.4 --position 0,0.01,0
both tok-b step sessions/pod-0.salon-b.turned --frames 7
# Durable once created: a session made and never touched again, and one
# from an uploaded groom file.
both tok-a create --preset straight-short --wisps 10 --id fresh
python3 "$(dirname "$0")/make_capture.py" hair fringe 200 0.001 x "$work/fringe.hair"
both tok-b create --groom-file "$work/fringe.hair" --id uploaded
# A head pose is kept within the next housekeeping pass (5 s), not at once.
both tok-a create --preset straight-short --wisps 10 --id posed
both tok-a head sessions/pod-0.salon-a.posed --axis 0,1,0 --angle 0.3
sleep 6
both tok-b create --preset straight-short --wisps 10 --id gone
both tok-b delete sessions/pod-0.salon-b.gone
[ -e "$work/state/pod-0.salon-b.gone.session" ] && fail "a deleted session's file is still there"

# Crash, a damaged file beside the good ones, and a restart.
kill -9 "$kept_pid"
wait "$kept_pid" 2>/dev/null || true
printf 'HSSF garbage' >"$work/state/pod-0.broken.session"
start "$work/kept2.log" "${common[@]}" --state-dir "$work/state"
kept=$port
grep -q "restored 5 sessions" "$work/kept2.log" || fail "not 5 sessions restored: $(cat "$work/kept2.log")"
grep -q "pod-0.broken.session moved to rejected/" "$work/kept2.log" || fail "damaged file not reported"
[ -e "$work/state/rejected/pod-0.broken.session" ] || fail "damaged file not moved aside"

# Same names, same tenants, same bits; and the same bits after more steps.
compare() {
  local tok=$1 name=$2 what=$3
  for p in $kept $twin; do
    HAIRSIM_TOKEN=$tok timeout 60 "$hairctl" --server "127.0.0.1:$p" snapshot export "$name" \
      -o "$work/$p.snap" >/dev/null || fail "export $name from $p ($what)"
  done
  cmp -s "$work/$kept.snap" "$work/$twin.snap" || fail "$name differs from its twin $what"
}
compare tok-a sessions/pod-0.salon-a.wet "after the restart"
compare tok-b sessions/pod-0.salon-b.turned "after the restart"
compare tok-a sessions/pod-0.salon-a.fresh "after the restart"
compare tok-b sessions/pod-0.salon-b.uploaded "after the restart"
compare tok-a sessions/pod-0.salon-a.posed "after the restart"
if HAIRSIM_TOKEN=tok-b "$hairctl" --server "127.0.0.1:$kept" get sessions/pod-0.salon-a.wet \
  >/dev/null 2>&1; then
  fail "the restored session changed tenant"
fi
both tok-a step sessions/pod-0.salon-a.wet --frames 5
both tok-b step sessions/pod-0.salon-b.turned --frames 5
compare tok-a sessions/pod-0.salon-a.wet "5 steps after the restart"
compare tok-b sessions/pod-0.salon-b.turned "5 steps after the restart"

# A full disk: a state dir on a 256 KiB tmpfs (in a mount namespace of the
# server's own). Creates past what it holds are refused RESOURCE_EXHAUSTED
# naming the disk, and leave no session; a change to a kept session whose
# save fails is refused so, and the session still answers.
mkdir "$work/small"
cat >"$work/small-disk.sh" <<SH
#!/bin/sh
exec unshare -m sh -c 'mount -t tmpfs -o size=256k tmpfs "$work/small" && exec "\$0" "\$@"' "$hairsimd" "\$@"
SH
chmod +x "$work/small-disk.sh"
hairsimd=$work/small-disk.sh start "$work/full.log" --listen 127.0.0.1:0 --render-contexts 0 \
  --pod pod-1 --state-dir "$work/small"
full() { timeout 60 "$hairctl" --server "127.0.0.1:$port" "$@"; }
made=0
for k in $(seq 12); do
  if full create --preset straight-short --wisps 40 --id "s$k" >/dev/null 2>"$work/err"; then
    made=$((made + 1))
  else
    grep -q "RESOURCE_EXHAUSTED: state: sessions/pod-1.s$k could not be kept on disk (.*No space left on device), so it was not made" \
      "$work/err" || fail "a create on a full disk: $(cat "$work/err")"
    break
  fi
done
[ "$made" -ge 1 ] && [ "$made" -lt 12 ] || fail "the 256 KiB disk held $made sessions"
[ "$(full list | wc -l)" -eq "$made" ] || fail "a refused create left a session: $(full list)"
if full step sessions/pod-1.s1 --frames 1 2>"$work/err"; then fail "a step whose save failed was OK"; fi
grep -q "RESOURCE_EXHAUSTED: state: sessions/pod-1.s1 could not be kept on disk" "$work/err" ||
  fail "a step on a full disk: $(cat "$work/err")"
full get sessions/pod-1.s1 | grep -q "t=0.03" || fail "the session lost its step in memory"

# Listening before restoring: sessions whose head meshes take about a
# second each to build again. Until they are back, health answers
# NOT_SERVING (and --answering passes, as the startup probe asks) and
# other calls UNAVAILABLE; then all serve.
python3 - "$work/slow.obj" <<'PY'
import random, sys
random.seed(2)
box = [(1, 3, 2), (2, 3, 4), (5, 6, 7), (6, 8, 7), (1, 2, 5), (2, 6, 5), (3, 7, 4), (4, 7, 8),
       (1, 5, 3), (3, 5, 7), (2, 4, 6), (4, 8, 6)]
with open(sys.argv[1], "w") as f:
    for v in [(x, y, z) for x in (-9, 9) for y in (-11, 11) for z in (-10, 10)]:
        f.write("v %g %g %g\n" % v)
    for t in box + [tuple(random.sample(range(1, 9), 3)) for _ in range(130)]:
        f.write("f %d %d %d\n" % t)
PY
mkdir "$work/slow"
slow_flags=(--listen 127.0.0.1:0 --render-contexts 0 --pod pod-2 --state-dir "$work/slow")
start "$work/slow1.log" "${slow_flags[@]}"
for k in 1 2 3 4; do
  timeout 60 "$hairctl" --server "127.0.0.1:$port" create --preset straight-short --wisps 10 \
    --head-mesh "$work/slow.obj" --id "m$k" >/dev/null || fail "a session on the slow mesh"
done
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
"$hairsimd" "${slow_flags[@]}" >"$work/slow2.log" 2>&1 &
pid=$!
pids+=("$pid")
port=$(await_log "$work/slow2.log" "$pid" 's/.*listening on .* (port \([0-9]*\)).*/\1/p' 300)
[ -n "$port" ] || fail "the restarted server did not listen"
slow() { timeout 20 "$hairctl" --server "127.0.0.1:$port" "$@"; }
[ "$(slow health --answering)" = NOT_SERVING ] || fail "health while restoring: $(slow health --answering)"
if slow get sessions/pod-2.m1 2>"$work/err"; then fail "a call answered while restoring"; fi
grep -q "UNAVAILABLE: server: restoring" "$work/err" || fail "a call while restoring: $(cat "$work/err")"
[ -n "$(await_log "$work/slow2.log" "$pid" '/hairsimd: serving/p' 600)" ] || fail "never served"
[ "$(slow health)" = SERVING ] || fail "not SERVING once restored"
[ "$(slow list | wc -l)" -eq 4 ] || fail "not 4 sessions back: $(slow list)"
echo "durability: ok ($made sessions filled the small disk)"
