#!/usr/bin/env bash
# Tenants end to end: hairsimd --auth-tokens with two tenants. Calls need a
# valid token (health stays open); a tenant never sees another's sessions
# (NOT_FOUND, not listed) nor its batch jobs; quotas hold; chosen ids and imports are the
# caller's; SIGHUP reloads the file (revoking and adding tenants); no token
# reaches the log. Usage: tenants_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
test=tenants
# shellcheck source=tests/lib.sh
source "$(dirname "$0")/lib.sh"
tok_a=token-of-salon-a-3f9c
tok_b=token-of-salon-b-77d1
tok_c=token-of-salon-c-0a2e
{
  echo "# token sha256, tenant, quota"
  echo "$(sha $tok_a) salon-a 3"
  echo "$(sha $tok_b) salon-b 5"
} >"$work/tokens"

start "$work/server.log" --listen 127.0.0.1:0 --render-contexts 1 --auth-tokens "$work/tokens"
ctl() { timeout 30 "$hairctl" --server "127.0.0.1:$port" "$@"; }
as() { local t=$1; shift; HAIRSIM_TOKEN=$t ctl "$@"; }
# Expects command $2... to fail with status name $1.
refused() {
  local want=$1
  shift
  if "$@" >"$work/out" 2>&1; then fail "accepted: $*"; fi
  grep -q "$want" "$work/out" || fail "$*: $(cat "$work/out")"
}

ctl health | grep -q SERVING || fail "health needs no token"
refused UNAUTHENTICATED ctl create --preset straight-short --wisps 5
refused UNAUTHENTICATED as wrong-token create --preset straight-short --wisps 5
refused UNAUTHENTICATED ctl --token "$tok_a"x list

a1=$(as $tok_a create --preset straight-short --wisps 5)
as $tok_a step "$a1" --frames 2 >/dev/null || fail "a's step"
for cmd in "get $a1" "step $a1 --frames 1" "delete $a1" "nodes $a1 --wisp-count 1"; do
  # shellcheck disable=SC2086
  refused NOT_FOUND as $tok_b $cmd
done
as $tok_b list | grep -q "$a1" && fail "b lists a's session"
as $tok_a list | grep -q "$a1" || fail "a does not list its session"

# Jobs are the tenant's own too: b neither sees nor touches a's.
printf 'session: {groom: {preset: straight-short, wisp_count: 5}}\nframes: 2000\nrender: {width: 32, height: 24}\n' >"$work/job.yaml"
job=$(as $tok_a batch "$work/job.yaml" --no-wait)
refused UNAUTHENTICATED ctl job "$job"
for cmd in "job $job" "cancel-job $job" "delete-job $job" "job-frames $job -o $work/stolen"; do
  # shellcheck disable=SC2086
  refused NOT_FOUND as $tok_b $cmd
done
as $tok_b jobs | grep -q "$job" && fail "b lists a's job"
as $tok_a jobs | grep -q "$job" || fail "a does not list its job"
as $tok_a delete-job "$job" >/dev/null || fail "a cannot delete its job"

# A chosen id is the tenant's own: both may choose it.
as $tok_a create --preset straight-short --wisps 5 --id salon-42 >/dev/null || fail "a's salon-42"
b42=$(as $tok_b create --preset straight-short --wisps 5 --id salon-42) || fail "b's salon-42"
# Quota: a holds 2 of 3.
as $tok_a create --preset straight-short --wisps 5 >/dev/null || fail "a's third"
refused "quota" as $tok_a create --preset straight-short --wisps 5

# A snapshot imports into the caller's tenant.
as $tok_a snapshot export "$a1" -o "$work/a1.snap" >/dev/null || fail "export"
b_import=$(as $tok_b snapshot import "$work/a1.snap" | grep -o 'sessions/[^ ]*' | head -1)
[ -n "$b_import" ] || fail "b's import"
as $tok_b get "$b_import" >/dev/null || fail "b cannot see its import"
refused NOT_FOUND as $tok_a get "$b_import"

# SIGHUP: b revoked, c added; a unchanged.
{
  echo "$(sha $tok_a) salon-a 3"
  echo "$(sha $tok_c) salon-c 1"
} >"$work/tokens"
kill -HUP "$pid"
for _ in $(seq 100); do grep -q "SIGHUP: 2 tenants" "$work/server.log" && break; sleep 0.1; done
grep -q "SIGHUP: 2 tenants" "$work/server.log" || fail "no reload"
refused UNAUTHENTICATED as $tok_b get "$b42"
as $tok_a get "$a1" >/dev/null || fail "a after the reload"
as $tok_c create --preset straight-short --wisps 5 >/dev/null || fail "c after the reload"
# A bad file keeps the tenants in force.
echo "not a line" >"$work/tokens"
kill -HUP "$pid"
for _ in $(seq 100); do grep -q "tenants in force stay" "$work/server.log" && break; sleep 0.1; done
grep -q "line 1" "$work/server.log" || fail "bad file not named"
as $tok_a get "$a1" >/dev/null || fail "a after a bad reload"

for t in $tok_a $tok_b $tok_c; do
  grep -q "$t" "$work/server.log" && fail "a token reached the log"
done
echo "tenants: ok"
