#!/usr/bin/env python3
"""Makes examples/bumpy-sphere.obj: the control mesh of the report's synthetic "sphere experiment"
(Grimm, section 8.1: "the cube control mesh with bumps (low and high frequencies)").

Each face of the cube (examples/cube.obj, vertices at +-1) is split into a 4 x 4 grid of quads,
spaced by equal angles, giving a closed all-quad mesh of 96 quads and 98 shared vertices whose 8
cube corners stay valence-3 vertices (genus 0; 98 + 192 + 96 = 386 charts). The grid vertices are
projected onto a sphere and moved radially to

    r = R * (1 + low(d) + high(vertex))

- low(d) is a smooth function of the direction d made of degree-2 and degree-3 spherical
  harmonics (no degree 1, so the lumps do not shift the centre), scaled to peak at +-LOW_AMP:
  a few broad lumps and dents.
- high(vertex) = HIGH_AMP * (1 - sum_i (-1)^c_i) / 2 for the vertex's integer grid coordinates
  c (in -2..2): +HIGH_AMP on the 24 vertices with two odd coordinates (the centre of each quarter
  of each cube face), -HIGH_AMP on the 26 with none (cube corners, edge midpoints, face centres),
  0 on the rest: 24 small bumps between 26 small dents, a pattern of period 2 edges along each
  face's grid lines, averaging about zero. (A vertex-by-vertex checker, (-1)^(a+b+c), would be
  higher still, but Catmull-Clark keeps only 1/9 of it in the limit; this pattern keeps 1/3.)

Catmull-Clark's limit surface lies inside the control hull, so the limit is measured here, since
`aspect info` prints only the control mesh's box: two refinement steps, then the limit-point rule
(n^2 v + 4 sum(edge neighbours) + sum(diagonal neighbours)) / (n (n + 5)) at every vertex, 1538
points of the limit surface. R is chosen so that the farthest of them is LIMIT_RADIUS from the
origin, and the mesh is shifted so that their bounding box is centred on the origin.

Standard library only; run from anywhere:  python3 examples/make_bumpy_sphere.py
(writes bumpy-sphere.obj beside this script, validates it and prints the limit's extent)
"""

import math
import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import objcheck  # noqa: E402

N = 4               # quads along each cube edge
LOW_AMP = 0.12      # peak |low(d)|
HIGH_AMP = 0.07     # height of the small bumps on the control mesh, relative to R
LIMIT_RADIUS = 1.15  # farthest point of the limit surface from the origin

# Degree-2 and degree-3 terms of low(d), d = (x, y, z) a unit vector (unnormalised harmonics).
LOW_TERMS = [
    (0.80, lambda x, y, z: x * y),
    (0.55, lambda x, y, z: 0.5 * (3.0 * z * z - 1.0)),
    (-0.45, lambda x, y, z: y * z),
    (0.35, lambda x, y, z: x * x - y * y),
    (0.70, lambda x, y, z: x * (x * x - 3.0 * z * z)),
    (0.55, lambda x, y, z: y * (5.0 * y * y - 3.0)),
    (-0.90, lambda x, y, z: x * y * z * 3.0),
]


def low_raw(d):
    return sum(c * f(*d) for c, f in LOW_TERMS)


def low_scale():
    """1 / max |low_raw| over a dense set of directions (a Fibonacci sphere)."""
    return 1.0 / max(abs(low_raw(d)) for d in fibonacci(20000))


def fibonacci(n):
    golden = math.pi * (3.0 - math.sqrt(5.0))
    for i in range(n):
        y = 1.0 - 2.0 * (i + 0.5) / n
        s = math.sqrt(1.0 - y * y)
        yield (s * math.cos(golden * i), y, s * math.sin(golden * i))


def normalize(p):
    n = math.sqrt(objcheck.dot(p, p))
    return (p[0] / n, p[1] / n, p[2] / n)


def grid_cube():
    """The cube with each face split into N x N quads: (integer grid coordinates in [-N/2, N/2]^3
    per vertex, 0-based quads counter-clockwise seen from outside)."""
    h = N // 2
    index, coords, faces = {}, [], []

    def vid(c):
        if c not in index:
            index[c] = len(coords)
            coords.append(c)
        return index[c]

    # For each face: its normal axis and sign, and two in-face axes (u, v) with u x v = normal.
    for axis in range(3):
        for sign in (1, -1):
            ua, va = (axis + 1) % 3, (axis + 2) % 3
            for i in range(-h, h):
                for j in range(-h, h):
                    quad = []
                    for (a, b) in ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)):
                        c = [0, 0, 0]
                        c[axis] = sign * h
                        c[ua] = a
                        c[va] = b
                        quad.append(vid(tuple(c)))
                    faces.append(quad if sign > 0 else quad[::-1])
    return coords, faces


def direction(c):
    """Unit direction of grid point c, spaced by equal angles along each face (tan mapping)."""
    h = N // 2
    p = tuple(math.tan(math.pi / 4.0 * ci / h) for ci in c)
    return normalize(p)


def high_sign(c):
    """+1 with two odd grid coordinates, -1 with none, 0 with one."""
    return (1 - sum(1 if ci % 2 == 0 else -1 for ci in c)) // 2


def displaced(coords, R, shift=(0.0, 0.0, 0.0), high_amp=HIGH_AMP):
    k = low_scale()
    out = []
    for c in coords:
        d = direction(c)
        r = R * (1.0 + LOW_AMP * k * low_raw(d) + high_amp * high_sign(c))
        out.append(tuple(r * d[i] - shift[i] for i in range(3)))
    return out


def limit_points(vertices, faces, levels=2):
    """Points of the Catmull-Clark limit surface: `levels` refinement steps, then the limit-point
    rule at every vertex of the (all-quad) refined mesh."""
    for _ in range(levels):
        vertices, faces = objcheck.catmull_clark(vertices, faces)
    edge_nb = defaultdict(set)
    diag_nb = defaultdict(list)
    for f in faces:
        for k in range(4):
            v = f[k]
            edge_nb[v].add(f[(k + 1) % 4])
            edge_nb[v].add(f[k - 1])
            diag_nb[v].append(f[(k + 2) % 4])
    out = []
    for v, p in enumerate(vertices):
        n = len(edge_nb[v])
        acc = [n * n * p[i] for i in range(3)]
        for u in edge_nb[v]:
            for i in range(3):
                acc[i] += 4.0 * vertices[u][i]
        for u in diag_nb[v]:
            for i in range(3):
                acc[i] += vertices[u][i]
        out.append(tuple(a / (n * (n + 5.0)) for a in acc))
    return out


def bbox(points):
    return ([min(p[i] for p in points) for i in range(3)], [max(p[i] for p in points) for i in range(3)])


def make():
    coords, faces = grid_cube()
    # The limit is linear in the control points, so scaling R scales it: measure at R = 1.
    lim = limit_points(displaced(coords, 1.0), faces)
    lo, hi = bbox(lim)
    centre = [(lo[i] + hi[i]) / 2.0 for i in range(3)]
    far = max(math.sqrt(objcheck.dot(objcheck.sub(p, centre), objcheck.sub(p, centre))) for p in lim)
    R = LIMIT_RADIUS / far
    shift = tuple(R * c for c in centre)
    return coords, displaced(coords, R, shift), faces, R, shift


def high_relief(coords, faces, R):
    """Radial relief that the small bumps add to the limit surface: the limit with and without
    high(), differenced along the radius; returns (min, max) of that difference."""
    with_high = limit_points(displaced(coords, R), faces)
    without = limit_points(displaced(coords, R, high_amp=0.0), faces)
    diffs = []
    for a, b in zip(with_high, without):
        d = normalize(b)
        diffs.append(objcheck.dot(objcheck.sub(a, b), d))
    return min(diffs), max(diffs)


HEADER = """Bumpy sphere (Grimm, section 8.1): the cube with each face split into %d x %d quads,
projected onto a sphere and displaced radially, r = R (1 + low(d) + high), R = %.4f:
low(d) = degree-2 and -3 spherical-harmonic lumps, peak +-%.2f; high = +-%.3f: + on the 24
vertices at the centres of the face quarters, - on the 26 at cube corners, edge midpoints and
face centres, 0 on the other 48.
%d quads, %d vertices, closed, genus 0, the 8 cube corners valence 3; 98 + 192 + 96 = 386 charts.
Catmull-Clark limit (estimated by the limit-point rule after 2 refinement steps):
radius %.3f .. %.3f, box (%.3f, %.3f, %.3f) .. (%.3f, %.3f, %.3f).
Generated by examples/make_bumpy_sphere.py (do not edit by hand). Faces counter-clockwise seen
from outside."""


def main():
    coords, vertices, faces, R, shift = make()
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bumpy-sphere.obj")
    lim = limit_points(vertices, faces)
    lo, hi = bbox(lim)
    radii = [math.sqrt(objcheck.dot(p, p)) for p in lim]
    header = HEADER % (N, N, R, LOW_AMP, HIGH_AMP, len(faces), len(vertices), min(radii), max(radii),
                       *lo, *hi)
    objcheck.write_obj(path, vertices, faces, header)
    v, f, tags = objcheck.read_obj(path)
    objcheck.full_check(v, f, "bumpy-sphere.obj", tags=tags, intersections=True, subdivide=2)
    cr = [math.sqrt(objcheck.dot(p, p)) for p in vertices]
    print("  R = %.4f, control radius %.3f .. %.3f, shift (%.4f, %.4f, %.4f)"
          % (R, min(cr), max(cr), *shift))
    print("  limit (limit-point rule after 2 steps, %d points): radius %.3f .. %.3f"
          % (len(lim), min(radii), max(radii)))
    print("  limit box (%.3f, %.3f, %.3f) .. (%.3f, %.3f, %.3f)" % (*lo, *hi))
    rl, rh = high_relief(coords, faces, R)
    print("  small bumps' relief on the limit: %.4f .. %.4f (radial, world units)" % (rl, rh))


if __name__ == "__main__":
    main()
