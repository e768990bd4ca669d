#!/usr/bin/env bash
# End to end: a real hairsimd on a loopback port driven by hairctl, then a
# graceful shutdown; and a second hairsimd given its flags as --flag=value
# (as deploy/k8s does). Both listen on ports the kernel picks, which their
# logs name. Usage: e2e_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
test=e2e
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"

# Stops server $1 with SIGTERM (at most 10 s) and expects a clean exit.
stop() {
  kill -TERM "$1"
  for _ in $(seq 100); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$1" 2>/dev/null; then fail "server did not stop on SIGTERM"; fi
  wait "$1" || fail "server exited non-zero"
}

start "$work/server.log" --listen 127.0.0.1:0 --pod e2e --render-contexts 1
server_pid=$pid
addr=127.0.0.1:$port
ctl() { timeout 120 "$hairctl" --server "$addr" "$@"; }

for _ in $(seq 50); do ctl health >/dev/null 2>&1 && break; sleep 0.2; done
[ "$(ctl health)" = SERVING ] || fail "server never became healthy"

name=$(ctl create --preset curly-short --id e2e-one)
[ "$name" = sessions/e2e.e2e-one ] || fail "unexpected session name $name"
ctl apply water "$name" --region section:crown --amount 0.8 | grep -q "nodes" || fail "apply water"
ctl apply fixative "$name" --region sphere:0,0.1,0,0.12 --strength 0.7 | grep -q "bonds" || fail "apply fixative"
ctl step "$name" --frames 20 | grep -q "t=0.66" || fail "step did not reach 20 frames"
ctl render "$name" -o "$work/frame.png" --width 200 --height 150 >/dev/null
[ "$(head -c 8 "$work/frame.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "not a PNG"
ctl --json nodes "$name" --wisp-count 2 | grep -q '"nodesPerWisp": *16' || fail "nodes json"
# Hair files: the format from the extension or --format; a PLY's header
# declares the points the call reports.
ctl export "$name" -o "$work/hair.ply" >"$work/export.txt"
points=$(sed -n 's/.* strands, \([0-9]*\) points.*/\1/p' "$work/export.txt")
[ -n "$points" ] || fail "export did not report its points: $(cat "$work/export.txt")"
head -c 300 "$work/hair.ply" | grep -aq "^element vertex $points\$" ||
  fail "the PLY does not declare the $points points exported"
ctl export "$name" -o "$work/skeletons.out" --format hair --source skeletons >/dev/null
[ "$(head -c 4 "$work/skeletons.out")" = HAIR ] || fail "not a .hair file"
if ctl export "$name" -o "$work/x.obj" 2>"$work/err"; then fail "export to .obj accepted"; fi
grep -q "format hair, data or ply" "$work/err" || fail "export's format error is unclear: $(cat "$work/err")"
# ... and back in: the exported strands as a new session's groom.
from_file=$(ctl create --groom-file "$work/hair.ply" --strands 6 --id e2e-file)
ctl get "$from_file" | grep -q "file" || fail "the session from a file does not say so: $(ctl get "$from_file")"
ctl step "$from_file" --frames 5 | grep -q "t=0.16" || fail "the session from a file does not step"
head -c 100 "$work/hair.ply" >"$work/cut.ply"
if ctl create --groom-file "$work/cut.ply" 2>"$work/err"; then fail "a truncated PLY was accepted"; fi
grep -q "groom.file.data: hair file" "$work/err" || fail "a bad groom file's error is unclear: $(cat "$work/err")"
ctl delete "$from_file" >/dev/null
# A mesh head (a rounded box, in centimetres, as OBJ) under preset hair.
python3 "$(dirname "$0")/make_capture.py" box-obj - 0 1 y "$work/head.obj"
on_mesh=$(ctl create --preset straight-short --wisps 40 --head-mesh "$work/head.obj")
ctl step "$on_mesh" --frames 5 | grep -q "t=0.16" || fail "a session on a mesh head does not step"
ctl render "$on_mesh" -o "$work/mesh.png" --width 120 --height 90 >/dev/null || fail "render on a mesh head"
printf 'v 0 0 0\nf 1 2 3\n' >"$work/bad.obj"
if ctl create --head-mesh "$work/bad.obj" 2>"$work/err"; then fail "a bad head mesh was accepted"; fi
grep -q "groom.head_mesh.data: head mesh: obj line 2" "$work/err" || fail "a bad mesh's error: $(cat "$work/err")"
ctl delete "$on_mesh" >/dev/null
# A small file whose 20,000 triangles each span the head would take hours
# to measure: refused at once, naming the bound.
python3 - "$work/spanning.obj" <<'PY'
import random, sys
random.seed(1)
with open(sys.argv[1], "w") as f:
    for v in [(x, y, z) for x in (-9, 9) for y in (-11, 11) for z in (-10, 10)]:
        f.write("v %g %g %g\n" % v)
    for _ in range(20000):
        f.write("f %d %d %d\n" % tuple(random.sample(range(1, 9), 3)))
PY
if timeout 20 "$hairctl" --server "$addr" create --preset straight-short --wisps 10 \
  --head-mesh "$work/spanning.obj" 2>"$work/err"; then
  fail "a mesh of 20,000 head-spanning triangles was accepted"
fi
grep -q "RESOURCE_EXHAUSTED: groom.head_mesh.data: head mesh: the triangles' boxes cover" "$work/err" ||
  fail "a mesh of spanning triangles: $(cat "$work/err")"
ctl --json get "$name" | grep -q '"simulatedTime"' || fail "get json"
if ctl get sessions/e2e.missing 2>"$work/err"; then fail "get of a missing session succeeded"; fi
grep -q "no session" "$work/err" || fail "missing-session error does not say so"
if ctl apply water "$name" --region box:0,0,0,0,1,1 2>"$work/err"; then fail "empty box accepted"; fi
grep -q "region.box" "$work/err" || fail "empty-box error does not name the field"
# An int flag takes a whole number that fits, not a truncated or wrapped one.
for frames in 2.5 1e99; do
  if ctl step "$name" --frames "$frames" 2>"$work/err"; then fail "--frames $frames accepted"; fi
  grep -q -- "--frames: not a whole number" "$work/err" || fail "--frames $frames: $(cat "$work/err")"
done
# The hair interaction, chosen at create (the server's default:
# volumetric), shown by get.
paper=$(ctl create --preset curly-short --wisps 40 --interaction pairwise)
ctl step "$paper" --frames 5 >/dev/null || fail "step of a pairwise session"
ctl get "$paper" | grep -q ", pairwise$" || fail "get does not say pairwise: $(ctl get "$paper")"
ctl get "$name" | grep -q ", volumetric$" || fail "the default is not volumetric: $(ctl get "$name")"
if ctl create --interaction hybrid 2>"$work/err"; then fail "--interaction hybrid accepted"; fi
grep -q -- "--interaction: 'hybrid'" "$work/err" || fail "--interaction hybrid: $(cat "$work/err")"

stop "$server_pid"
grep -q "stopped" "$work/server.log" || fail "no clean stop in the log"

# Every flag as --flag=value, for hairsimd and hairctl alike.
start "$work/eq-form.log" --listen=127.0.0.1:0 --pod=eq-form --render-contexts=0 --threads=2 \
  --max-sessions=4 --idle-timeout=3600
eq_pid=$pid
eq() { timeout 60 "$hairctl" --server="127.0.0.1:$port" "$@"; }
[ "$(eq health)" = SERVING ] || fail "the --flag=value server is not healthy"
eq_name=$(eq create --preset=straight-short --wisps=10 --id=eq)
[ "$eq_name" = sessions/eq-form.eq ] || fail "unexpected session name $eq_name"
eq step "$eq_name" --frames=3 | grep -q "t=0.1 " || fail "step --frames=3 on the --flag=value server"
stop "$eq_pid"
# Plaintext only on loopback addresses, not on names that start like one.
if timeout 10 "$hairsimd" --listen 127.attacker.example:50999 2>"$work/err"; then
  fail "plaintext on 127.attacker.example accepted"
fi
grep -q "plaintext only on loopback" "$work/err" || fail "a 127.-named host: $(cat "$work/err")"
if "$hairsimd" --max-sessions=0 2>"$work/err"; then fail "--max-sessions=0 accepted"; fi
grep -q -- "--max-sessions: 1..100000" "$work/err" || fail "--max-sessions=0: $(cat "$work/err")"
# --help lists every command and flag, on stdout, and succeeds.
"$hairctl" --help >"$work/help" || fail "hairctl --help exited non-zero"
for word in create list get delete apply env head step render nodes stream snapshot health demo --server --json --tls-ca --token; do
  grep -q -- "$word" "$work/help" || fail "hairctl --help does not list $word"
done
"$hairsimd" --help >"$work/help" || fail "hairsimd --help exited non-zero"
for flag in --listen --max-sessions --max-total-nodes --threads --render-contexts --idle-timeout --render-platform --pod; do
  grep -q -- "$flag" "$work/help" || fail "hairsimd --help does not list $flag"
done
echo "e2e: ok"
