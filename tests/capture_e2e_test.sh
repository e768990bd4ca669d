#!/usr/bin/env bash
# Captured hair end to end: files in the layouts other tools write
# (make_capture.py: hapPLY with nsegs and edges, edge-only PLY, .data,
# .hair with a header thickness; a trimesh head mesh), in millimetres,
# centimetres and metres, +X, +Y and +Z up, 300 to 100,000 strands, sent
# by hairctl to a real hairsimd with no flag beyond --groom-file (and
# --head-mesh). Each imports with its unit and up axis found, rests
# (no wisp tip moves 2 cm in 2 s of calm), renders, and exports back into
# a new session. Usage: capture_e2e_test.sh HAIRSIMD HAIRCTL
set -euo pipefail
hairsimd=$1
hairctl=$2
test=capture_e2e
here=$(dirname "$0")
# shellcheck source=tests/lib.sh
source "$here/lib.sh"

start "$work/server.log" --listen 127.0.0.1:0 --pod cap --render-contexts 1
ctl() { timeout 120 "$hairctl" --server "127.0.0.1:$port" "$@"; }
make() { python3 "$here/make_capture.py" "$@"; }

# The largest move of a strand's last point between two .hair files of
# the same strands, in metres, with the median and 99th percentile.
tip_move() {
  python3 - "$1" "$2" <<'PY'
import struct, sys
def read(path):
    b = open(path, "rb").read()
    strands, points, flags, default = struct.unpack_from("<4I", b, 4)
    at = 128
    segs = struct.unpack_from("<%dH" % strands, b, at) if flags & 1 else [default] * strands
    at += 2 * strands if flags & 1 else 0
    return segs, struct.unpack_from("<%df" % (3 * points), b, at)
(sa, a), (sb, b) = read(sys.argv[1]), read(sys.argv[2])
assert sa == sb, "the exports hold different strands"
t, moves = -1, []
for n in sa:
    t += n + 1
    moves.append(sum((a[3 * t + k] - b[3 * t + k]) ** 2 for k in range(3)) ** 0.5)
moves.sort()
print("%.4f (median %.4f, 99th %.4f, %d tips)" % (moves[-1], moves[len(moves) // 2],
                                                 moves[int(0.99 * len(moves))], len(moves)))
PY
}

# create_from FILE EXPECT [FLAG...]: a session from FILE whose import line
# says EXPECT (its unit and up axis); prints the session's name.
create_from() {
  local file=$1 expect=$2
  shift 2
  local name
  name=$(ctl create --groom-file "$file" "$@" 2>"$work/import.txt") ||
    fail "$(basename "$file") was refused: $(cat "$work/import.txt")"
  grep -q -- "$expect" "$work/import.txt" ||
    fail "$(basename "$file"): expected '$expect' in: $(cat "$work/import.txt")"
  echo "$name"
}

# rests NAME WHAT: NAME's wisp tips move less than 2 cm in 60 frames of
# calm; it renders, and its strands export and import again.
rests() {
  local name=$1 what=$2 move
  ctl export "$name" -o "$work/before.hair" --source skeletons >/dev/null
  ctl step "$name" --frames 60 | grep -q "t=2 s" || fail "$what did not step 60 frames"
  ctl export "$name" -o "$work/after.hair" --source skeletons >/dev/null
  move=$(tip_move "$work/before.hair" "$work/after.hair")
  echo "$what: largest wisp tip move in 2 s: $move m"
  awk -v m="${move%% *}" 'BEGIN { exit !(m < 0.02) }' || fail "$what does not rest: $move m"
  ctl render "$name" -o "$work/frame.png" --width 160 --height 120 >/dev/null
  [ "$(head -c 8 "$work/frame.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
    fail "$what: not a PNG"
  ctl export "$name" -o "$work/back.hair" --source skeletons >/dev/null
  ctl delete "$(ctl create --groom-file "$work/back.hair" 2>/dev/null)" >/dev/null ||
    fail "$what: its own export does not import"
  ctl delete "$name" >/dev/null
}

# A fringe in millimetres, +X up, on its own trimesh head mesh.
make happly fringe 300 0.001 x "$work/fringe.ply"
make head - 0 0.001 x "$work/head.ply"
name=$(create_from "$work/fringe.ply" "0.001 m per unit (guessed), up x (guessed)" \
  --head-mesh "$work/head.ply")
rests "$name" "a hapPLY fringe on its head mesh"

# The same strands in four layouts make the same wisps, bit for bit.
make edges fringe 300 0.001 x "$work/fringe-edges.ply"
make data fringe 300 0.001 x "$work/fringe.data"
make hair fringe 300 0.001 x "$work/fringe.hair"
for f in fringe.ply fringe-edges.ply fringe.data fringe.hair; do
  name=$(create_from "$work/$f" "imported 300 of 300 strands")
  ctl export "$name" -o "$work/$f.wisps.hair" --source skeletons >/dev/null
  ctl delete "$name" >/dev/null
  cmp -s "$work/fringe.ply.wisps.hair" "$work/$f.wisps.hair" ||
    fail "$f's wisps differ from the hapPLY file's"
done
# ... and with the up axis given, as found.
name=$(create_from "$work/fringe.hair" "up x," --up x)
grep -q "up x (guessed)" "$work/import.txt" && fail "--up x was reported as guessed"
rests "$name" "a .hair fringe on the head placed under it"

# A crown of 100,000 strands in centimetres, +Y up, as .data.
make data crown 100000 0.01 y "$work/crown.data"
name=$(create_from "$work/crown.data" "imported 100000 of 100000 strands as 500 wisps: 0.01 m per unit (guessed), up y (guessed)")
rests "$name" "a 100,000-strand .data crown"

# A crown in metres, +Z up, as edge-only PLY.
make edges crown 2000 1 z "$work/crown.ply"
name=$(create_from "$work/crown.ply" "1 m per unit (guessed), up z (guessed)")
rests "$name" "an edge-only PLY crown"

# A file whose edges branch is refused, naming the edge element.
python3 - "$work/fringe-edges.ply" "$work/branch.ply" <<'PY'
import sys
b = open(sys.argv[1], "rb").read()
i = b.index(b"end_header\n") + len(b"end_header\n")
# Vertex 1's second edge (1, 2) made (0, 2): vertex 0 then has two next points.
head, body = b[:i], bytearray(b[i:])
edges_at = body.rfind(b"\x01\x00\x00\x00\x02\x00\x00\x00")
body[edges_at:edges_at + 4] = b"\x00\x00\x00\x00"
open(sys.argv[2], "wb").write(head + bytes(body))
PY
if ctl create --groom-file "$work/branch.ply" 2>"$work/err"; then fail "a branching PLY was accepted"; fi
grep -q "edge" "$work/err" || fail "a branching PLY's error does not name the edges: $(cat "$work/err")"
echo "a branching PLY: $(cat "$work/err")"
echo "capture_e2e: ok"
