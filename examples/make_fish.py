#!/usr/bin/env python3
"""Makes examples/fish.obj: a fish control mesh for Catmull-Clark subdivision.

The body is a lofted tube of 15 elliptical rings of 16 vertices along the x axis (nose at +x,
+y up, the fish's sides facing +z and -z). The nose is closed by a band of 8 triangles and
8 quads that halves the ring to 8 vertices and a strip of 3 quads; the caudal peduncle is
closed by a strip of 7 quads from which the forked tail fin (caudal) is extruded in two lobes.
A dorsal fin is extruded upward from four top quads, two pectoral fins sideways and backward
from the lower flanks, and a ventral (anal) fin downward; each eye is a two-quad patch inset
and fanned into six triangles around a slightly raised centre (valence 6). The result is closed,
consistently oriented, manifold and genus 0, and neither the mesh nor its Catmull-Clark
refinement intersects itself (checked when this script runs).

Standard library only; run from anywhere:
    python3 examples/make_fish.py   (writes fish.obj beside this script and validates it)
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import objcheck  # noqa: E402

RING = 16  # vertices per body ring; j = 0..7 on the +z side (from the top down), 8..15 on -z

# Body stations from the nose back: x, half height h, half width w, centre height yc.
STATIONS = [
    (1.80, 0.300, 0.210, -0.02),
    (1.62, 0.420, 0.270, 0.00),
    (1.50, 0.490, 0.300, 0.01),
    (1.38, 0.550, 0.325, 0.02),
    (1.15, 0.630, 0.350, 0.03),
    (0.85, 0.700, 0.370, 0.03),
    (0.50, 0.750, 0.380, 0.03),
    (0.15, 0.750, 0.370, 0.02),
    (-0.20, 0.700, 0.340, 0.01),
    (-0.55, 0.600, 0.290, 0.00),
    (-0.85, 0.480, 0.220, 0.00),
    (-1.10, 0.370, 0.155, 0.00),
    (-1.30, 0.290, 0.110, 0.00),
    (-1.45, 0.245, 0.080, 0.00),
    (-1.57, 0.225, 0.065, 0.00),
]
NOSE = (1.93, 0.20, 0.13, -0.03)  # the 8-vertex ring in front of station 0


class Mesh:
    """Faces are vertex-index lists, counter-clockwise seen from outside. Edits keep that."""

    def __init__(self):
        self.v = []
        self.f = []

    def add_vertex(self, p):
        self.v.append(tuple(p))
        return len(self.v) - 1

    def add_face(self, face):
        self.f.append(list(face))
        return len(self.f) - 1

    def boundary(self, region):
        """Directed edges of the region's faces whose twin is not in the region (a loop, in the
        faces' own direction)."""
        inside = set()
        for fi in region:
            face = self.f[fi]
            for k in range(len(face)):
                inside.add((face[k], face[(k + 1) % len(face)]))
        return [(a, b) for (a, b) in inside if (b, a) not in inside]

    def extrude(self, region, move):
        """Extrudes the faces `region` (a disk): every region vertex gets a copy at move(i, p),
        the region faces move onto the copies and each boundary edge a->b gets the wall
        [a, b, b', a']. Returns the old-to-new vertex map."""
        verts = sorted(set(i for fi in region for i in self.f[fi]))
        copy = {i: self.add_vertex(move(i, self.v[i])) for i in verts}
        walls = self.boundary(region)
        for fi in region:
            self.f[fi] = [copy[i] for i in self.f[fi]]
        for a, b in walls:
            self.add_face([a, b, copy[b], copy[a]])
        return copy

    def extrude_steps(self, region, positions):
        """Extrudes `region` len(positions) times; step s puts the copy of every original
        region vertex i at positions[s](i, original position of i)."""
        origin = {i: i for fi in region for i in self.f[fi]}
        base = {i: self.v[i] for i in origin}
        for place in positions:
            copy = self.extrude(region, lambda i, p, place=place: place(origin[i], base[origin[i]]))
            origin = {new: origin[old] for old, new in copy.items()}

    def poke(self, region, centre):
        """Replaces a disk of faces by a fan of triangles around a new vertex at `centre`
        (the region's faces become None; faces() drops them)."""
        edges = dict(self.boundary(region))
        c = self.add_vertex(centre)
        start = next(iter(edges))
        loop, a = [], start
        while True:
            loop.append(a)
            a = edges[a]
            if a == start or len(loop) > len(edges):
                break
        assert len(loop) == len(edges), "poke: the region is not a disk"
        for fi in region:
            self.f[fi] = None
        for k in range(len(loop)):
            self.add_face([loop[k], loop[(k + 1) % len(loop)], c])

    def faces(self):
        return [f for f in self.f if f is not None]


def ring_point(station, theta):
    x, h, w, yc = station
    return (x, yc + h * math.cos(theta), w * math.sin(theta))


def build():
    m = Mesh()
    R = len(STATIONS)
    theta = [(j + 0.5) * 2.0 * math.pi / RING for j in range(RING)]
    ring = [[m.add_vertex(ring_point(s, t)) for t in theta] for s in STATIONS]

    def body_quad(r, j):  # between rings r and r+1, vertices j and j+1
        j1 = (j + 1) % RING
        return [ring[r][j], ring[r + 1][j], ring[r + 1][j1], ring[r][j1]]

    quad_id = {}
    for r in range(R - 1):
        for j in range(RING):
            quad_id[(r, j)] = m.add_face(body_quad(r, j))

    # Nose: ring 0 (16) -> 8-vertex nose ring by triangles and quads, then a strip of 3 quads.
    nose = [m.add_vertex(ring_point(NOSE, (k + 0.5) * 2.0 * math.pi / 8)) for k in range(8)]
    o = ring[0]
    for k in range(8):
        m.add_face([nose[k], o[2 * k], o[2 * k + 1]])
        m.add_face([nose[k], o[2 * k + 1], o[(2 * k + 2) % RING], nose[(k + 1) % 8]])
    for k in range(3):
        m.add_face([nose[k], nose[k + 1], nose[6 - k], nose[7 - k]])

    # Tail end: a strip of 7 quads across the last ring; level i joins T[i] (+z) and T[15-i].
    T = ring[R - 1]
    strip = [m.add_face([T[i + 1], T[i], T[15 - i], T[14 - i]]) for i in range(7)]

    # ---- caudal fin ----
    x_end = STATIONS[-1][0]

    def side(p):
        return 1.0 if p[2] > 0 else -1.0

    # Fin base: a short step back that widens the strip vertically and sets the thickness.
    m.extrude(strip, lambda i, p: (x_end - 0.14, p[1] * 1.35, side(p) * 0.045))
    # Upper lobe from strip quads 0-2 (levels 0..3), lower lobe from quads 4-6 (levels 4..7);
    # quad 3 stays as the bottom of the fork. Each step places a lobe cross-section between a
    # point on the lobe's outer (leading) edge and one on its inner (trailing) edge.
    lobe_steps = [  # (outer dx, outer dy, inner dx, inner dy, half thickness)
        (0.22, 0.20, 0.30, 0.04, 0.036),
        (0.50, 0.42, 0.62, 0.22, 0.028),
        (0.80, 0.62, 0.90, 0.48, 0.020),
        (1.00, 0.72, 1.04, 0.64, 0.012),
    ]
    for lobe, up in ((strip[0:3], 1.0), (strip[4:7], -1.0)):
        xb = m.v[m.f[lobe[0]][0]][0]
        ys = [m.v[i][1] for fi in lobe for i in m.f[fi]]
        y_out = max(ys) if up > 0 else min(ys)
        y_in = min(ys) if up > 0 else max(ys)
        steps = []
        for odx, ody, idx_, idy, half in lobe_steps:
            def place(i, b, odx=odx, ody=ody, idx_=idx_, idy=idy, half=half, y_out=y_out,
                      y_in=y_in, up=up):
                f = (b[1] - y_out) / (y_in - y_out)  # 0 on the outer edge, 1 on the inner
                outer = (xb - odx, y_out + up * ody)
                inner = (xb - idx_, y_in + up * idy)
                return (outer[0] + f * (inner[0] - outer[0]), outer[1] + f * (inner[1] - outer[1]),
                        side(b) * half)
            steps.append(place)
        m.extrude_steps(lobe, steps)

    # ---- dorsal fin: the four top quads between stations 5 and 9, swept back ----
    top = [quad_id[(r, RING - 1)] for r in range(5, 9)]
    x0, x1 = STATIONS[5][0], STATIONS[9][0]
    dorsal = []
    for rise, chord, sweep, thin in ((0.10, 0.97, 0.02, 0.85), (0.38, 0.80, 0.16, 0.55),
                                     (0.62, 0.52, 0.38, 0.35)):
        def place(i, b, rise=rise, chord=chord, sweep=sweep, thin=thin):
            t = (b[0] - x1) / (x0 - x1)  # 0 at the back, 1 at the front of the fin's base
            # The front of the fin rises higher than its back; the fin leans back.
            return (x1 - sweep + t * chord * (x0 - x1), b[1] + rise * (0.55 + 0.45 * t),
                    b[2] * thin)
        dorsal.append(place)
    m.extrude_steps(top, dorsal)

    # ---- pectoral fins: two quads on each lower flank behind the head, out and back ----
    for sgn in (1.0, -1.0):
        js = 4 if sgn > 0 else RING - 6  # the quad band centred 22.5 degrees below the side
        region = [quad_id[(r, js)] for r in (4, 5)]
        ys = [m.v[i][1] for fi in region for i in m.f[fi]]
        ymid = 0.5 * (max(ys) + min(ys))
        xs0, xs1 = STATIONS[4][0], STATIONS[6][0]
        pect = []
        for out, back, down, flat, chord in ((0.08, 0.03, 0.02, 0.60, 0.95),
                                             (0.30, 0.22, 0.10, 0.28, 0.80),
                                             (0.50, 0.48, 0.18, 0.16, 0.50)):
            def place(i, b, out=out, back=back, down=down, flat=flat, chord=chord):
                t = (b[0] - xs1) / (xs0 - xs1)
                return (xs1 - back + t * chord * (xs0 - xs1),
                        ymid + (b[1] - ymid) * flat - down,
                        b[2] + sgn * out)
            pect.append(place)
        m.extrude_steps(region, pect)

    # ---- ventral (anal) fin: two bottom quads between stations 10 and 12 ----
    bottom = [quad_id[(r, RING // 2 - 1)] for r in (10, 11)]
    xa0, xa1 = STATIONS[10][0], STATIONS[12][0]
    anal = []
    for drop, chord, sweep, thin in ((0.08, 0.95, 0.02, 0.8), (0.30, 0.60, 0.20, 0.45)):
        def place(i, b, drop=drop, chord=chord, sweep=sweep, thin=thin):
            t = (b[0] - xa1) / (xa0 - xa1)
            return (xa1 - sweep + t * chord * (xa0 - xa1), b[1] - drop * (0.6 + 0.4 * t),
                    b[2] * thin)
        anal.append(place)
    m.extrude_steps(bottom, anal)

    # ---- eyes: a two-quad patch on each side, inset, then fanned around a raised centre ----
    for sgn in (1.0, -1.0):
        js = 2 if sgn > 0 else RING - 4
        region = [quad_id[(r, js)] for r in (1, 2)]
        pts = [m.v[i] for fi in region for i in set(m.f[fi])]
        c = objcheck.centroid(list(set(pts)))
        def place(i, b, c=c):
            # Narrower in x than in y, so that the smoothed eye comes out round.
            return (c[0] + (b[0] - c[0]) * 0.45, c[1] + (b[1] - c[1]) * 0.75,
                    c[2] + (b[2] - c[2]) * 0.6 + sgn * 0.05)
        m.extrude(region, place)
        m.poke(region, (c[0], c[1], c[2] + sgn * 0.13))
    return m


def main():
    m = build()
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fish.obj")
    objcheck.write_obj(path, m.v, m.faces(), """Fish: body along x (nose at +x), +y up, sides facing +-z; about 4.7 x 2.4 x 1.7 units.
Lofted body of 16-vertex rings, nose closed by triangles and quads, forked caudal fin, dorsal,
two pectoral and a ventral fin extruded from the body, eyes fanned into triangles (valence 6).
Closed, genus 0, no self-intersections (also after two Catmull-Clark steps).
Generated by examples/make_fish.py (do not edit by hand). Faces counter-clockwise seen from outside.""")
    v, f, tags = objcheck.read_obj(path)
    objcheck.full_check(v, f, "fish.obj", tags=tags, intersections=True, subdivide=2)


if __name__ == "__main__":
    main()
