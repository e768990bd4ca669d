#!/usr/bin/env bash
# Batch jobs' disk budgets: hairsimd --tenant-jobs-disk 1 --jobs-disk 2
# (MiB) with two tenants. Salon A's long shot fails RESOURCE_EXHAUSTED
# naming --tenant-jobs-disk once its frames reach 1 MiB, keeping what it
# wrote; salon B's small shot still runs; deleting A's job gives its room
# back; a server whose whole budget is under one tenant's stops a shot at
# --jobs-disk; with --keep-jobs 1 a done job and its frames go within the
# next housekeeping (5 s). Usage: job_disk_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
test=job_disk
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
printf '%s salon-a 4\n%s salon-b 4\n' "$(sha tok-a)" "$(sha tok-b)" >"$work/tokens"
cat >"$work/long.yaml" <<'YAML'
session: {groom: {preset: curly-short, wisp_count: 40, strands_per_wisp: 6}}
frames: 400
render: {width: 320, height: 240}
YAML
cat >"$work/small.yaml" <<'YAML'
session: {groom: {preset: straight-short, wisp_count: 10, strands_per_wisp: 4}}
frames: 3
render: {width: 64, height: 48}
YAML

# Waits for job $2 (as token $1) to end; prints its line.
ended() {
  for _ in $(seq 600); do
    line=$(HAIRSIM_TOKEN=$1 ctl job "$2")
    case "$line" in *running* | *queued*) sleep 0.1 ;; *) echo "$line"; return 0 ;; esac
  done
  fail "job $2 did not end: $line"
}

start "$work/server.log" --listen 127.0.0.1:0 --render-contexts 1 --auth-tokens "$work/tokens" \
  --tenant-jobs-disk 1 --jobs-disk 2
ctl() { timeout 120 "$hairctl" --server "127.0.0.1:$port" "$@"; }
long=$(HAIRSIM_TOKEN=tok-a ctl batch "$work/long.yaml" --no-wait)
line=$(ended tok-a "$long")
case "$line" in
  *failed*RESOURCE_EXHAUSTED*"--tenant-jobs-disk"*) ;;
  *) fail "a shot past its tenant's disk: $line" ;;
esac
kept=$(echo "$line" | sed -n 's|.* failed  \([0-9]*\)/400 frames, \([0-9]*\) KiB.*|\2|p')
[ -n "$kept" ] && [ "$kept" -le 1024 ] && [ "$kept" -gt 900 ] ||
  fail "the failed shot keeps $kept KiB, not just under 1 MiB: $line"
small=$(HAIRSIM_TOKEN=tok-b ctl batch "$work/small.yaml" --no-wait)
ended tok-b "$small" | grep -q "succeeded  3/3 frames" || fail "salon B's shot: $(ended tok-b "$small")"
HAIRSIM_TOKEN=tok-a ctl delete-job "$long" >/dev/null
again=$(HAIRSIM_TOKEN=tok-a ctl batch "$work/small.yaml" --no-wait)
ended tok-a "$again" | grep -q "succeeded  3/3 frames" ||
  fail "salon A's room did not come back: $(ended tok-a "$again")"

start "$work/total.log" --listen 127.0.0.1:0 --render-contexts 1 --auth-tokens "$work/tokens" \
  --tenant-jobs-disk 4 --jobs-disk 1
long=$(HAIRSIM_TOKEN=tok-a ctl batch "$work/long.yaml" --no-wait)
ended tok-a "$long" | grep -q "failed.*RESOURCE_EXHAUSTED.*--jobs-disk" ||
  fail "a shot past the server's disk budget: $(ended tok-a "$long")"

mkdir "$work/jobs"
start "$work/expire.log" --listen 127.0.0.1:0 --render-contexts 1 --auth-tokens "$work/tokens" \
  --keep-jobs 1 --jobs-dir "$work/jobs"
short=$(HAIRSIM_TOKEN=tok-b ctl batch "$work/small.yaml" --no-wait)
ended tok-b "$short" | grep -q "succeeded" || fail "the short shot: $(ended tok-b "$short")"
[ -d "$work/jobs/${short#jobs/}" ] || fail "the done job has no directory"
for _ in $(seq 150); do
  HAIRSIM_TOKEN=tok-b ctl job "$short" >/dev/null 2>&1 || break
  sleep 0.1
done
if HAIRSIM_TOKEN=tok-b ctl job "$short" 2>"$work/err"; then fail "a done job outlived --keep-jobs 1"; fi
grep -q NOT_FOUND "$work/err" || fail "an expired job: $(cat "$work/err")"
[ -d "$work/jobs/${short#jobs/}" ] && fail "an expired job's frames are still on disk"
grep -q "deleted 1 jobs done over 1 s ago" "$work/expire.log" || fail "the expiry is not logged"
echo "job_disk: ok (a tenant's failed shot kept $kept KiB)"
