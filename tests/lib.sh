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
# Starts hairsimd with flags $2... (its output in $1, which names the port
# the kernel gave it); sets pid and port once it listens (at most 30 s).
start() {
  local log=$1
  shift
  "$hairsimd" "$@" >"$log" 2>&1 &
  pid=$!
  pids+=("$pid")
  port=
  for _ in $(seq 300); do
    port=$(sed -n 's/.*listening on .* (port \([0-9]*\)).*/\1/p' "$log")
    [ -n "$port" ] && return 0
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  fail "hairsimd $* did not start"
}
# The SHA-256 of $1, hex (as a tenants file holds a token).
sha() { printf '%s' "$1" | sha256sum | cut -d' ' -f1; }
