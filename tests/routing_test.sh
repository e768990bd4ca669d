#!/usr/bin/env bash
# Session-affine routing on loopback: three hairsimd pods behind nginx with
# deploy/nginx's config rendered for loopback, TLS on both legs (nginx
# terminates the client's and re-encrypts to the pods, as in the cluster). Every call of a session must
# land on its pod; streams and large frames pass; a stopped pod gives a clear
# error for its own sessions while the others keep working.
# Usage: routing_test.sh HAIRSIMD HAIRCTL FLOOD
set -euo pipefail
hairsimd=$1
hairctl=$2
flood=$3
here=$(cd "$(dirname "$0")" && pwd)
command -v nginx >/dev/null || { echo "routing: nginx is not installed (scripts/setup installs it)"; exit 1; }
work=$(mktemp -d)
chmod 777 "$work"
pids=()
# TERM: nginx's master stops its workers, then itself. kill -9 on the
# master alone left the workers running, holding the inherited descriptors
# of whatever started the test (a build lock, in CI).
stop_nginx() {
  [ -f "$work/nginx.pid" ] || return 0
  local master
  master=$(cat "$work/nginx.pid")
  kill -TERM "$master" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$master" 2>/dev/null || return 0; sleep 0.1; done
  pkill -9 -P "$master" 2>/dev/null || true
  kill -9 "$master" 2>/dev/null || true
}
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  stop_nginx
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "routing: $*"; tail -n 20 "$work"/*.log 2>/dev/null; exit 1; }

"$here/make_certs.sh" "$work" localhost IP:127.0.0.1 || fail "could not make certificates"
tls=(--tls-cert "$work/server.crt" --tls-key "$work/server.key")
base=$(( 21000 + RANDOM % 20000 ))
pairs=()
for i in 0 1 2; do
  port=$(( base + i ))
  "$hairsimd" --listen "127.0.0.1:$port" --pod "pod-$i" --render-contexts 1 "${tls[@]}" \
    >"$work/pod-$i.log" 2>&1 &
  pids+=($!)
  pairs+=("pod-$i=127.0.0.1:$port")
done
router=127.0.0.1:$(( base + 3 ))
"$here/../deploy/nginx/render.sh" loopback "$work" "$router" "$work" "${pairs[@]}" >"$work/nginx.conf"
nginx -t -p "$work" -c "$work/nginx.conf" >"$work/nginx-t.log" 2>&1 || fail "nginx rejects the config"
nginx -p "$work" -c "$work/nginx.conf" -g "daemon on;" || fail "nginx did not start"

ctl() { timeout 120 "$hairctl" --server "$router" --tls-ca "$work/ca.crt" "$@"; }
for i in 0 1 2; do
  for _ in $(seq 50); do
    timeout 5 "$hairctl" --server "${pairs[$i]#*=}" --tls-ca "$work/ca.crt" health >/dev/null 2>&1 && break
    sleep 0.2
  done
done
# The router speaks only TLS to clients.
if timeout 10 "$hairctl" --server "$router" health >/dev/null 2>&1; then
  fail "the router answered plaintext"
fi

# Sessions created through the router land on every pod (round robin).
names=()
for _ in 1 2 3 4 5 6; do names+=("$(ctl create --preset straight-short --wisps 20 --strands 4)"); done
pods_seen=$(printf '%s\n' "${names[@]}" | sed 's|sessions/\([a-z0-9-]*\)\..*|\1|' | sort -u | wc -l)
[ "$pods_seen" -ge 2 ] || fail "all sessions landed on one pod: ${names[*]}"

# Every call of a session reaches its own pod (another pod would answer NOT_FOUND).
for n in "${names[@]}"; do
  pod=${n#sessions/}
  pod=${pod%%.*}
  ctl apply water "$n" --region all --amount 0.5 >/dev/null || fail "apply on $n"
  ctl step "$n" --frames 3 >/dev/null || fail "step on $n"
  ctl --json get "$n" | grep -q "\"pod\": *\"$pod\"" || fail "get of $n answered by another pod"
  ctl nodes "$n" --wisp-count 1 >/dev/null || fail "nodes on $n"
done

# Streaming and a large frame (2048x2048 RGBA = 16 MiB) through the router.
ctl stream "${names[0]}" -o "$work/frames" --frames 3 --fps 10 --width 96 --height 72 >/dev/null || fail "stream"
[ "$(ls "$work/frames" | wc -l)" -eq 3 ] || fail "stream delivered $(ls "$work/frames" | wc -l) frames"
ctl render "${names[1]}" -o "$work/big.rgba" --encoding raw --width 2048 --height 2048 >/dev/null || fail "large frame"
[ "$(stat -c %s "$work/big.rgba")" -eq $(( 2048 * 2048 * 4 )) ] || fail "large frame truncated"
ctl snapshot export "${names[2]}" -o "$work/snap.bin" >/dev/null || fail "snapshot export"
ctl snapshot import "$work/snap.bin" >/dev/null || fail "snapshot import through the router"

# Batch jobs through the router: each call of a job (its frames, a
# follow, a get, a delete) reaches the pod that holds it. Three jobs land
# on at least two pods.
cat >"$work/shot.yaml" <<'YAML'
session: {groom: {preset: straight-short, wisp_count: 20, strands_per_wisp: 4}}
frames: 4
render: {width: 64, height: 48}
YAML
jobs_seen=()
for k in 1 2 3; do
  ctl batch "$work/shot.yaml" -o "$work/shot-$k" --mp4 >"$work/batch-$k.txt" 2>&1 ||
    fail "batch $k through the router: $(cat "$work/batch-$k.txt")"
  [ -s "$work/shot-$k/shot.mp4" ] || fail "batch $k wrote no shot.mp4"
  job=$(sed -n 's|.*\(jobs/[a-z0-9.-]*\).*|\1|p' "$work/batch-$k.txt" | head -n 1)
  [ -n "$job" ] || fail "batch $k did not name its job: $(cat "$work/batch-$k.txt")"
  jobs_seen+=("$job")
done
job_pods=$(printf '%s\n' "${jobs_seen[@]}" | sed 's|jobs/\([a-z0-9-]*\)\..*|\1|' | sort -u | wc -l)
[ "$job_pods" -ge 2 ] || fail "all jobs landed on one pod: ${jobs_seen[*]}"
for job in "${jobs_seen[@]}"; do
  ctl job "$job" | grep -q "succeeded  4/4 frames" || fail "job $job: $(ctl job "$job" 2>&1)"
  ctl job-frames "$job" -o "$work/again" >/dev/null || fail "job-frames of $job"
  ctl delete-job "$job" >/dev/null || fail "delete-job $job"
done

# Bodies over a call's cap stop at the router with a gRPC error that
# says so: 8 MiB to GetJob (4 MiB cap), while the snapshot import and
# the 16 MiB frame above passed.
answer=$(HAIRSIM_FLOOD_CA="$work/ca.crt" HAIRSIM_FLOOD_METHOD=GetJob timeout 60 "$flood" "$router" 8)
case "$answer" in
  "RESOURCE_EXHAUSTED: request body over the router's cap for this call"*) ;;
  *) fail "an 8 MiB GetJob through the router: $answer" ;;
esac

# Stop pod-1: its sessions fail clearly, the others keep working.
kill -TERM "${pids[1]}"
wait "${pids[1]}" 2>/dev/null || true
for n in "${names[@]}"; do
  if [[ "$n" == sessions/pod-1.* ]]; then
    if ctl step "$n" --frames 1 2>"$work/err"; then fail "step on a stopped pod's session succeeded"; fi
    grep -q "unavailable" "$work/err" || fail "unclear error for a stopped pod: $(cat "$work/err")"
  else
    ctl step "$n" --frames 1 >/dev/null || fail "session $n on a live pod stopped working"
  fi
done
echo "routing: ok (${#names[@]} sessions on $pods_seen pods)"
