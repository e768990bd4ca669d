#!/usr/bin/env python3
"""Writes captured hair as other tools lay it out, for the end-to-end tests.

  make_capture.py KIND PART STRANDS UNIT UP OUT

KIND: happly (binary PLY as hairutil's hapPLY writer lays it out: float x, y,
z and uchar red, green, blue per vertex, an element strand of ushort nsegs and
an element edge of int vertex1, vertex2), edges (the same without the strand
element: strands only from the edges), data (USC-HairSalon .data: int32
strand count, then per strand an int32 point count and float x, y, z),
hair (cyHair .hair with segments and points arrays and the header's default
thickness of 1 file unit), or head (a head mesh as trimesh writes a binary
PLY: float x, y, z and double s, t per vertex, uchar-counted int faces, open
at the neck; STRANDS ignored), or box-obj (a closed rounded box head about
the origin in centimetres, +Y up, as OBJ; the other arguments ignored).
PART: fringe (front top of the scalp) or crown (the top), each strand lying 5%
over the head's ellipsoid and running down it, of 5 to 21 points and uneven
lengths. UNIT: metres per file unit (0.001 for millimetres). UP: the file's
up axis, x, y or z. The head's centre is away from the origin.
"""
import math
import struct
import sys

RADII = (0.085, 0.1, 0.095)  # m, the head in its own frame (+Y up, +Z front)
WHERE = (0.15, 0.13, 0.12)  # m, where the file puts the head's centre


def to_file(p, unit, up):
    """A head-frame point (m, +Y up) in the file's units and up axis."""
    x, y, z = p
    q = {"x": (y, -x, z), "y": (x, y, z), "z": (x, -z, y)}[up]
    return tuple((q[k] + WHERE[k]) / unit for k in range(3))


def strands(part, count, unit, up):
    out = []
    for s in range(count):
        u = (s + 0.5) / count
        if part == "fringe":
            phi, theta0 = math.pi / 2 + 0.9 * (u - 0.5), 0.55 + 0.15 * ((7.3 * u) % 1.0)
        else:
            phi, theta0 = 2.4 * s, 0.35 * math.sqrt(u)
        points = 5 + (s * 7) % 17
        reach = 0.4 + 0.5 * ((3.7 * u) % 1.0)
        line = []
        for k in range(points):
            th = theta0 + reach * k / (points - 1)
            d = (math.sin(th) * math.cos(phi), math.cos(th), math.sin(th) * math.sin(phi))
            line.append(to_file(tuple(1.05 * d[i] * RADII[i] for i in range(3)), unit, up))
        out.append(line)
    return out


def happly(lines, counts):
    points = sum(len(s) for s in lines)
    edges = points - len(lines)
    head = ("ply\nformat binary_little_endian 1.0\n"
            "comment Written with hapPLY (https://github.com/nmwsharp/happly)\n"
            f"element vertex {points}\nproperty float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n")
    if counts:
        head += f"element strand {len(lines)}\nproperty ushort nsegs\n"
    head += f"element edge {edges}\nproperty int vertex1\nproperty int vertex2\nend_header\n"
    body = bytearray(head.encode())
    for s in lines:
        for p in s:
            body += struct.pack("<fffBBB", *p, 40, 139, 94)
    if counts:
        body += b"".join(struct.pack("<H", len(s) - 1) for s in lines)
    at = 0
    for s in lines:
        body += b"".join(struct.pack("<ii", at + k, at + k + 1) for k in range(len(s) - 1))
        at += len(s)
    return bytes(body)


def data(lines):
    body = bytearray(struct.pack("<i", len(lines)))
    for s in lines:
        body += struct.pack("<i", len(s))
        body += b"".join(struct.pack("<fff", *p) for p in s)
    return bytes(body)


def cyhair(lines):
    points = sum(len(s) for s in lines)
    body = bytearray(b"HAIR" + struct.pack("<IIII", len(lines), points, 1 | 2, 0))
    body += struct.pack("<5f", 1.0, 0.0, 1.0, 1.0, 1.0)  # thickness, transparency, rgb
    body += b"captured".ljust(88, b"\0")
    body += b"".join(struct.pack("<H", len(s) - 1) for s in lines)
    for s in lines:
        body += b"".join(struct.pack("<fff", *p) for p in s)
    return bytes(body)


def superellipsoid(radii, power, rings, segs):
    """Vertices and faces (0-based) of a superellipsoid about the origin, +Y up,
    from its top pole down; its bottom pole, the last vertex, closes it."""
    v = [(0.0, radii[1], 0.0)]
    for i in range(1, rings):
        for j in range(segs):
            th, ph = math.pi * i / rings, 2 * math.pi * j / segs
            d = (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
            r = sum(abs(d[k] / radii[k]) ** power for k in range(3)) ** (-1 / power)
            v.append(tuple(r * c for c in d))
    v.append((0.0, -radii[1], 0.0))
    at = lambda i, j: 1 + (i - 1) * segs + j % segs
    f = [(0, at(1, j + 1), at(1, j)) for j in range(segs)]
    for i in range(1, rings - 1):
        for j in range(segs):
            f += [(at(i, j), at(i, j + 1), at(i + 1, j + 1)),
                  (at(i, j), at(i + 1, j + 1), at(i + 1, j))]
    f += [(len(v) - 1, at(rings - 1, j), at(rings - 1, j + 1)) for j in range(segs)]
    return v, f


def head(unit, up):
    """The head as a trimesh PLY, open at the neck (its bottom pole left out)."""
    v, f = superellipsoid(RADII, 2.0, 24, 32)
    bottom = len(v) - 1
    f = [t for t in f if bottom not in t]
    v = v[:bottom]
    body = bytearray(("ply\nformat binary_little_endian 1.0\n"
                      "comment https://github.com/mikedh/trimesh\n"
                      f"element vertex {len(v)}\nproperty float x\nproperty float y\n"
                      "property float z\nproperty double s\nproperty double t\n"
                      f"element face {len(f)}\nproperty list uchar int vertex_indices\n"
                      "end_header\n").encode())
    for p in v:
        body += struct.pack("<fffdd", *to_file(p, unit, up), 0.5, 0.5)
    for t in f:
        body += struct.pack("<Biii", 3, *t)
    return bytes(body)


def box_obj():
    """A rounded box head (8.5 x 10.5 x 10 cm half-widths) about the origin,
    in centimetres, +Y up, closed, as OBJ text."""
    v, f = superellipsoid((8.5, 10.5, 10.0), 4.0, 16, 24)
    return ("".join("v %g %g %g\n" % p for p in v) +
            "".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in f)).encode()


def main():
    kind, part, count, unit, up, out = sys.argv[1:]
    count, unit = int(count), float(unit)
    if kind == "head":
        blob = head(unit, up)
    elif kind == "box-obj":
        blob = box_obj()
    else:
        lines = strands(part, count, unit, up)
        blob = {"happly": lambda: happly(lines, True), "edges": lambda: happly(lines, False),
                "data": lambda: data(lines), "hair": lambda: cyhair(lines)}[kind]()
    with open(out, "wb") as f:
        f.write(blob)


if __name__ == "__main__":
    main()
