#!/usr/bin/env bash
# Batch jobs end to end: `hairctl batch` on a YAML shot (hair from a file,
# water, wind, a camera path) against a real hairsimd keeping a state dir;
# every frame fetched, an MP4 that ffprobe reads with as many frames; a
# cancelled job; readable errors; and after a restart the finished job and
# its frames still there, byte for byte. Usage: batch_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
test=batch
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"

start "$work/server.log" --listen 127.0.0.1:0 --pod batch --render-contexts 1 \
  --state-dir "$work/state"
addr=127.0.0.1:$port
ctl() { timeout 300 "$hairctl" --server "$addr" "$@"; }

# Real hair in: a small groom's strands as a .hair file beside the spec.
seed=$(ctl create --preset wavy-short --wisps 40)
ctl export "$seed" -o "$work/groom.hair" >/dev/null
ctl delete "$seed" >/dev/null
cat >"$work/shot.yaml" <<'YAML'
# 12 frames at 24 fps: the crown wetted at frame 3, wind from frame 6, the
# camera from the front round to three-quarter.
session:
  groom:
    file: {format: HAIR_FILE_FORMAT_HAIR, path: groom.hair}
    strands_per_wisp: 6
  seed: 7
frames: 12
fps: 24
render: {width: 200, height: 150, supersample: 2}
events:
  - frame: 3
    apply: {substance: WATER, amount: 0.9, region: {section: crown}}
  - frame: 6
    environment:
      wind: {speed: 6, direction: {x: 1, y: 0, z: 0}}
camera_path:
  - {frame: 0, camera: {view: front}}
  - {frame: 11, camera: {view: three-quarter}}
YAML
ctl batch "$work/shot.yaml" -o "$work/frames" --mp4 --id shot >"$work/batch.txt" 2>&1 ||
  fail "batch failed: $(cat "$work/batch.txt")"
[ "$(ls "$work/frames"/frame-*.png | wc -l)" = 12 ] || fail "not 12 frames: $(ls "$work/frames")"
for f in "$work/frames"/frame-*.png; do
  [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$f is not a PNG"
done
cmp -s "$work/frames/frame-000000.png" "$work/frames/frame-000011.png" &&
  fail "the first and last frames are the same picture"
probe=$(ffprobe -v error -count_frames -select_streams v:0 \
  -show_entries stream=nb_read_frames,width,height -of csv=p=0 "$work/frames/shot.mp4")
[ "$probe" = "200,150,12" ] || fail "the MP4 is not 200x150 with 12 frames: '$probe'"
ctl job batch.shot | grep -q "^jobs/batch.shot  succeeded  12/12 frames" ||
  fail "job does not say it succeeded: $(ctl job batch.shot)"
ctl jobs | grep -q "jobs/batch.shot" || fail "jobs does not list the shot"

# A long job, left to run, then cancelled: it stops, its frames stay.
cat >"$work/long.yaml" <<'YAML'
session: {groom: {preset: curly-short, wisp_count: 30, strands_per_wisp: 4}}
frames: 100000
render: {width: 64, height: 48}
YAML
long=$(ctl batch "$work/long.yaml" --no-wait)
for _ in $(seq 300); do
  ctl job "$long" | grep -q "running  [1-9]" && break
  sleep 0.1
done
ctl cancel-job "$long" >/dev/null
for _ in $(seq 300); do ctl job "$long" | grep -q "cancelled" && break; sleep 0.1; done
ctl job "$long" | grep -q "cancelled  [1-9][0-9]*/100000 frames" ||
  fail "the cancelled job does not say so: $(ctl job "$long")"
ctl job-frames "$long" -o "$work/long" >/dev/null
[ "$(ls "$work/long" | wc -l)" -ge 1 ] || fail "the cancelled job kept no frames"
ctl delete-job "$long" >/dev/null
if ctl job "$long" 2>"$work/err"; then fail "a deleted job is still there"; fi
grep -q "NOT_FOUND" "$work/err" || fail "a deleted job's error: $(cat "$work/err")"

# Readable errors: YAML that does not parse, a field out of range.
printf 'frames: [1,\n' >"$work/broken.yaml"
if ctl batch "$work/broken.yaml" -o "$work/x" 2>"$work/err"; then fail "broken YAML accepted"; fi
grep -q "broken.yaml: line" "$work/err" || fail "broken YAML: $(cat "$work/err")"
printf 'frames: 0\n' >"$work/zero.yaml"
if ctl batch "$work/zero.yaml" -o "$work/x" 2>"$work/err"; then fail "frames 0 accepted"; fi
grep -q "INVALID_ARGUMENT: spec.frames" "$work/err" || fail "frames 0: $(cat "$work/err")"
printf 'frames: 2\nrender: {widht: 10}\n' >"$work/typo.yaml"
if ctl batch "$work/typo.yaml" -o "$work/x" 2>"$work/err"; then fail "a misspelt field accepted"; fi
grep -q "widht" "$work/err" || fail "a misspelt field: $(cat "$work/err")"

# A restart on the same state dir: the shot and its frames come back.
kill -TERM "$pid"
wait "$pid" || fail "the server did not stop cleanly"
start "$work/server2.log" --listen 127.0.0.1:0 --pod batch --render-contexts 1 \
  --state-dir "$work/state"
addr=127.0.0.1:$port
ctl job batch.shot | grep -q "succeeded  12/12" || fail "the shot did not survive a restart: $(ctl job batch.shot)"
ctl job-frames batch.shot -o "$work/again" >/dev/null
for f in "$work/frames"/frame-*.png; do
  cmp -s "$f" "$work/again/$(basename "$f")" || fail "$(basename "$f") changed across the restart"
done
echo "batch: ok"
