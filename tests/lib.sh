# Shared by the shell tests; source it after setting hairsimd, hairctl and
# test (the test's name, for its messages). Gives a work dir removed at
# exit, every server started killed at exit, fail(), and start().
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "$test: $*"
  tail -n 20 "$work"/*.log 2>/dev/null || true
  exit 1
}
# Prints what sed script $3 makes of log $1 once it makes anything, while
# process $2 runs (at most $4 tenths of a second); nothing if it never does.
await_log() {
  local out
  for _ in $(seq "$4"); do
    out=$(sed -n "$3" "$1")
    [ -n "$out" ] && { echo "$out"; return 0; }
    kill -0 "$2" 2>/dev/null || break
    sleep 0.1
  done
  return 0
}
# Starts hairsimd with flags $2... (its output in $1, which names the port
# the kernel gave it); sets pid and port once it serves (at most 30 s to
# listen, 60 s more to restore what it keeps).
start() {
  local log=$1
  shift
  "$hairsimd" "$@" >"$log" 2>&1 &
  pid=$!
  pids+=("$pid")
  port=$(await_log "$log" "$pid" 's/.*listening on .* (port \([0-9]*\)).*/\1/p' 300)
  [ -n "$port" ] || fail "hairsimd $* did not start"
  # It listens first, then restores what it keeps and serves.
  [ -n "$(await_log "$log" "$pid" '/hairsimd: serving/p' 600)" ] ||
    fail "hairsimd $* listened but never served"
}
# The SHA-256 of $1, hex (as a tenants file holds a token).
sha() { printf '%s' "$1" | sha256sum | cut -d' ' -f1; }
