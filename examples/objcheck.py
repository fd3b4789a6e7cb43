#!/usr/bin/env python3
"""Validation of Catmull-Clark control meshes in OBJ form, shared by the example generators.

Checks that every face has at least three distinct, in-range vertices, that every edge has at most
two faces and they use it in opposite directions (consistent orientation), that the faces around
every vertex form a single fan (manifold vertices), that no vertex is unused, that the mesh is
closed (when asked), that a closed mesh encloses positive volume (outward normals), and optionally
that the mesh, or its Catmull-Clark refinement, has no self-intersections. Prints V, E, F, the Euler
characteristic, the genus, boundary loops, and the vertex-valence and face-size histograms.

Standard library only. Usage:
    python3 examples/objcheck.py MESH.obj [--open] [--intersections] [--subdivide N]
As a module: `import objcheck; objcheck.check(vertices, faces, ...)` (0-based faces).
"""

import argparse
import math
import sys
from collections import Counter, defaultdict


class MeshError(Exception):
    pass


FLOAT_MAX = 3.4028234663852886e38  # largest single-precision float


# ---- reading and writing --------------------------------------------------------------------


def read_obj(path):
    """Returns (vertices, faces, tags); faces are 0-based vertex index lists. Raises MeshError."""
    vertices, faces, tags = [], [], []
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.readlines()
    except UnicodeDecodeError:
        raise MeshError("%s: not a text file" % path)
    # Malformed numbers raise ValueError, which main() reports.
    for number, line in enumerate(lines, 1):
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if words[0] == "v":
            vertices.append(tuple(float(w) for w in words[1:4]))
        elif words[0] == "f":
            face = []
            for w in words[1:]:
                k = int(w.split("/")[0])
                if k == 0:
                    raise MeshError("%s: line %d: vertex index 0 (OBJ counts from 1)" % (path, number))
                face.append(k - 1 if k > 0 else len(vertices) + k)
            faces.append(face)
        elif words[0] == "t":
            tags.append((number, words[1:]))
    return vertices, faces, tags


def write_obj(path, vertices, faces, header, tags=()):
    """Writes an OBJ with a comment header, `v` lines, 1-based `f` lines and `t` tag lines."""
    with open(path, "w", encoding="utf-8") as f:
        for line in header.strip("\n").split("\n"):
            f.write("# " + line + "\n" if line else "#\n")
        for x, y, z in vertices:
            f.write("v %s %s %s\n" % (_num(x), _num(y), _num(z)))
        for face in faces:
            f.write("f " + " ".join(str(i + 1) for i in face) + "\n")
        for tag in tags:
            f.write(tag + "\n")


def _num(x):
    s = "%.6f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


# ---- topology -------------------------------------------------------------------------------


def check(vertices, faces, closed=True, name="mesh", tags=()):
    """Validates a mesh; raises MeshError with a reason, or returns a dict of statistics."""
    V, F = len(vertices), len(faces)
    if F == 0:
        raise MeshError("%s: no faces" % name)
    for vi, x in enumerate(vertices):
        if len(x) != 3 or not all(math.isfinite(c) for c in x):
            raise MeshError("%s: vertex %d %r is not three finite numbers" % (name, vi, x))
        if any(abs(c) > FLOAT_MAX for c in x):
            raise MeshError("%s: vertex %d %r is beyond single-precision range" % (name, vi, x))

    undirected = defaultdict(list)
    for fi, face in enumerate(faces):
        if len(face) < 3:
            raise MeshError("%s: face %d has %d vertices" % (name, fi, len(face)))
        if len(set(face)) != len(face):
            raise MeshError("%s: face %d repeats a vertex: %r" % (name, fi, face))
        for v in face:
            if not 0 <= v < V:
                raise MeshError("%s: face %d references vertex %d of %d (0-based)" % (name, fi, v, V))
        for k in range(len(face)):
            a, b = face[k], face[(k + 1) % len(face)]
            undirected[(min(a, b), max(a, b))].append(fi)
    for e, fs in undirected.items():
        if len(fs) > 2:
            raise MeshError("%s: edge %d-%d has %d faces (non-manifold edge)" % (name, e[0], e[1], len(fs)))
    directed = {}
    for fi, face in enumerate(faces):
        for k in range(len(face)):
            e = (face[k], face[(k + 1) % len(face)])
            if e in directed:
                raise MeshError(
                    "%s: edge %d-%d is used in the same direction by faces %d and %d: "
                    "inconsistent orientation" % (name, e[0], e[1], directed[e], fi))
            directed[e] = fi
    boundary = [(a, b) for (a, b) in directed if (b, a) not in directed]
    if closed and boundary:
        a, b = boundary[0]
        raise MeshError("%s: not closed: %d boundary edges, e.g. %d-%d" % (name, len(boundary), a, b))

    used = set(v for face in faces for v in face)
    if len(used) != V:
        unused = sorted(set(range(V)) - used)
        raise MeshError("%s: %d unused vertices, e.g. %d" % (name, len(unused), unused[0]))

    # Manifold vertices: a face with ... p -> v -> n ... ("corner" of v) continues, across the
    # edge v-n, into the face that has n -> v, i.e. the corner whose p is n. Walking these links
    # from a fan start (a corner whose edge p -> v has no twin) must visit every corner of v.
    corners = defaultdict(list)  # v -> [(prev, next)]
    for face in faces:
        m = len(face)
        for k, v in enumerate(face):
            corners[v].append((face[k - 1], face[(k + 1) % m]))
    for v, cs in corners.items():
        by_prev = {p: n for p, n in cs}
        nexts = set(n for _, n in cs)
        start = next((c for c in cs if c[0] not in nexts), cs[0])
        seen, n = 1, start[1]
        while n in by_prev and n != start[0] and seen <= len(cs):
            n = by_prev[n]
            seen += 1
        if seen != len(cs):
            raise MeshError("%s: vertex %d is non-manifold (its %d faces form more than one fan)"
                            % (name, v, len(cs)))

    E = len(undirected)
    chi = V - E + F
    loops = boundary_loops(boundary)
    parts = components(V, faces)
    genus2 = 2 * parts - chi - len(loops)  # summed over the connected components
    stats = {
        "V": V, "E": E, "F": F, "chi": chi, "boundaries": len(loops), "components": parts,
        "genus": genus2 // 2 if genus2 % 2 == 0 else genus2 / 2,
        "face_sizes": dict(sorted(Counter(len(f) for f in faces).items())),
    }
    # Valence is the number of edges at a vertex.
    edges_at = Counter()
    for a, b in undirected:
        edges_at[a] += 1
        edges_at[b] += 1
    stats["valence"] = dict(sorted(Counter(edges_at.values()).items()))
    stats["non_quads"] = sum(1 for f in faces if len(f) != 4)
    if closed:
        vol = signed_volume(vertices, faces)
        stats["volume"] = vol
        if vol <= 0:
            raise MeshError("%s: encloses volume %g <= 0: faces are oriented inward" % (name, vol))
    lo = [min(x[i] for x in vertices) for i in range(3)]
    hi = [max(x[i] for x in vertices) for i in range(3)]
    stats["bbox"] = (lo, hi)
    check_tags(tags, V, F, undirected, name)
    return stats


def components(V, faces):
    parent = list(range(V))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for face in faces:
        for v in face[1:]:
            parent[root(v)] = root(face[0])
    return len(set(root(v) for v in range(V)))


def boundary_loops(boundary):
    nxt = {a: b for a, b in boundary}
    loops, seen = [], set()
    for a in nxt:
        if a in seen:
            continue
        loop, v = [], a
        while v not in seen:
            seen.add(v)
            loop.append(v)
            v = nxt.get(v, a)
        loops.append(loop)
    return loops


def check_tags(tags, V, F, undirected, name):
    for number, words in tags:
        kind = words[0]
        counts = [int(c) for c in words[1].split("/")]
        rest = words[2:]
        ints = [int(w) for w in rest[: counts[0]]]
        if kind == "crease":
            for a, b in zip(ints[0::2], ints[1::2]):
                if (min(a, b), max(a, b)) not in undirected:
                    raise MeshError("%s: line %d: crease on %d-%d, which is not an edge" % (name, number, a, b))
        elif kind == "corner":
            if any(not 0 <= v < V for v in ints):
                raise MeshError("%s: line %d: corner vertex out of range" % (name, number))
        elif kind == "hole":
            if any(not 0 <= f < F for f in ints):
                raise MeshError("%s: line %d: hole face out of range" % (name, number))


def signed_volume(vertices, faces):
    vol = 0.0
    for face in faces:
        c = centroid([vertices[i] for i in face])
        for k in range(len(face)):
            a, b = vertices[face[k]], vertices[face[(k + 1) % len(face)]]
            vol += dot(c, cross(a, b)) / 6.0
    return vol


# ---- geometry helpers -----------------------------------------------------------------------


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def centroid(points):
    n = float(len(points))
    return (sum(p[0] for p in points) / n, sum(p[1] for p in points) / n,
            sum(p[2] for p in points) / n)


# ---- Catmull-Clark (closed meshes, no tags), for checking the smoothed shape ------------------


def catmull_clark(vertices, faces):
    """One step of Catmull-Clark refinement of a closed mesh; returns (vertices, quads)."""
    V = len(vertices)
    face_pts = [centroid([vertices[i] for i in f]) for f in faces]
    edge_faces = defaultdict(list)
    for fi, f in enumerate(faces):
        for k in range(len(f)):
            a, b = f[k], f[(k + 1) % len(f)]
            edge_faces[(min(a, b), max(a, b))].append(fi)
    edge_index, edge_pts = {}, []
    for e, fs in edge_faces.items():
        if len(fs) != 2:
            raise MeshError("catmull_clark needs a closed mesh")
        a, b = vertices[e[0]], vertices[e[1]]
        f0, f1 = face_pts[fs[0]], face_pts[fs[1]]
        edge_index[e] = V + len(face_pts) + len(edge_pts)
        edge_pts.append(tuple((a[i] + b[i] + f0[i] + f1[i]) / 4.0 for i in range(3)))
    vf = defaultdict(list)
    ve = defaultdict(list)
    for fi, f in enumerate(faces):
        for v in f:
            vf[v].append(fi)
    for a, b in edge_faces:
        ve[a].append(b)
        ve[b].append(a)
    new_v = []
    for v in range(V):
        n = len(ve[v])
        Q = centroid([face_pts[fi] for fi in vf[v]])
        R = centroid([tuple((vertices[v][i] + vertices[u][i]) / 2.0 for i in range(3)) for u in ve[v]])
        S = vertices[v]
        new_v.append(tuple((Q[i] + 2.0 * R[i] + (n - 3.0) * S[i]) / n for i in range(3)))
    out_v = new_v + face_pts + edge_pts
    quads = []
    for fi, f in enumerate(faces):
        m = len(f)
        for k in range(m):
            prev_v, v, next_v = f[k - 1], f[k], f[(k + 1) % m]
            quads.append([v, edge_index[(min(v, next_v), max(v, next_v))], V + fi,
                          edge_index[(min(prev_v, v), max(prev_v, v))]])
    return out_v, quads


# ---- self-intersection ----------------------------------------------------------------------


def triangles_of(vertices, faces):
    """Triangles (as vertex-index triples into the returned points): triangles stay, larger
    faces become a fan around their centroid, so non-planar faces are represented fairly."""
    points = list(vertices)
    tris = []
    for f in faces:
        if len(f) == 3:
            tris.append(tuple(f))
            continue
        c = len(points)
        points.append(centroid([vertices[i] for i in f]))
        for k in range(len(f)):
            tris.append((f[k], f[(k + 1) % len(f)], c))
    return points, tris


def _segment_hits_triangle(p, q, a, b, c, eps=1e-12):
    """Parameter t in [0,1] where segment p->q crosses triangle abc (None if it does not)."""
    d = sub(q, p)
    e1, e2 = sub(b, a), sub(c, a)
    h = cross(d, e2)
    det = dot(e1, h)
    if abs(det) < eps:
        return None
    inv = 1.0 / det
    s = sub(p, a)
    u = dot(s, h) * inv
    if u < 0.0 or u > 1.0:
        return None
    qv = cross(s, e1)
    v = dot(d, qv) * inv
    if v < 0.0 or u + v > 1.0:
        return None
    t = dot(e2, qv) * inv
    return t if 0.0 <= t <= 1.0 else None


def self_intersections(points, tris, limit=10):
    """Pairs of triangles that cross each other. Triangles sharing an edge are not compared;
    triangles sharing a vertex count only if they cross away from it."""
    lo = [min(p[i] for p in points) for i in range(3)]
    hi = [max(p[i] for p in points) for i in range(3)]
    diag = math.sqrt(sum((hi[i] - lo[i]) ** 2 for i in range(3)))
    boxes = []
    for t in tris:
        ps = [points[i] for i in t]
        boxes.append(([min(p[i] for p in ps) for i in range(3)], [max(p[i] for p in ps) for i in range(3)]))
    # Grid with cells about the size of the typical triangle.
    mean = sum(max(b[1][i] - b[0][i] for i in range(3)) for b in boxes) / len(boxes)
    cell = max(mean, 1e-9)
    grid = defaultdict(list)
    for ti, (bl, bh) in enumerate(boxes):
        r = [range(int(math.floor((bl[i] - lo[i]) / cell)), int(math.floor((bh[i] - lo[i]) / cell)) + 1)
             for i in range(3)]
        for x in r[0]:
            for y in r[1]:
                for z in r[2]:
                    grid[(x, y, z)].append(ti)
    found, tested = [], set()
    tol = 1e-9 * diag
    for members in grid.values():
        for ii in range(len(members)):
            i = members[ii]
            for jj in range(ii + 1, len(members)):
                j = members[jj]
                key = (i, j) if i < j else (j, i)
                if key in tested:
                    continue
                tested.add(key)
                bi, bj = boxes[i], boxes[j]
                if any(bi[1][k] < bj[0][k] - tol or bj[1][k] < bi[0][k] - tol for k in range(3)):
                    continue
                ti, tj = tris[i], tris[j]
                shared = set(ti) & set(tj)
                if len(shared) >= 2:
                    continue
                if _triangles_cross(points, ti, tj, shared):
                    found.append(key)
                    if len(found) >= limit:
                        return found
    return found


def _triangles_cross(points, ti, tj, shared):
    sv = next(iter(shared)) if shared else None
    for (s, o) in ((ti, tj), (tj, ti)):
        a, b, c = (points[k] for k in o)
        for k in range(3):
            e0, e1 = s[k], s[(k + 1) % 3]
            if sv is not None and sv in (e0, e1):
                # Ignore the touch at the shared vertex itself.
                p, q = points[e0], points[e1]
                t = _segment_hits_triangle(p, q, a, b, c)
                if t is None:
                    continue
                if (e0 == sv and t < 1e-6) or (e1 == sv and t > 1 - 1e-6):
                    continue
                return True
            if _segment_hits_triangle(points[e0], points[e1], a, b, c) is not None:
                return True
    return False


# ---- cameras --------------------------------------------------------------------------------


def frame_camera(vertices, faces, direction, fill=0.7, width=640, height=480, fov_y_deg=40.0,
                 levels=2):
    """A look-at camera (Aspect's camera JSON as a dict) on the line `direction` from the object
    (pointing from the object toward the eye, +y up), at the distance at which the smoothed
    object (`levels` Catmull-Clark steps) spans `fill` of the frame in its tighter dimension,
    aimed so that its projection is centred."""
    pts = vertices
    f = faces
    for _ in range(levels):
        pts, f = catmull_clark(pts, f)
    n = math.sqrt(dot(direction, direction))
    d = tuple(c / n for c in direction)
    right = cross((-d[0], -d[1], -d[2]), (0.0, 1.0, 0.0))
    rn = math.sqrt(dot(right, right))
    right = tuple(c / rn for c in right)
    up = cross(right, (-d[0], -d[1], -d[2]))
    lo = [min(p[i] for p in pts) for i in range(3)]
    hi = [max(p[i] for p in pts) for i in range(3)]
    target = [(lo[i] + hi[i]) / 2.0 for i in range(3)]
    t = math.tan(math.radians(fov_y_deg) / 2.0)
    aspect = width / float(height)

    def extent(dist, target):
        eye = [target[i] + dist * d[i] for i in range(3)]
        xs, ys = [], []
        for p in pts:
            q = sub(p, eye)
            z = -dot(q, d)
            xs.append(dot(q, right) / (z * t * aspect))
            ys.append(dot(q, up) / (z * t))
        return (min(xs), max(xs), min(ys), max(ys))

    radius = 0.5 * math.sqrt(sum((hi[i] - lo[i]) ** 2 for i in range(3)))
    dist = 3.0 * radius
    for _ in range(6):
        lo_d, hi_d = radius * 1.01, radius * 50.0
        for _ in range(60):
            mid = 0.5 * (lo_d + hi_d)
            x0, x1, y0, y1 = extent(mid, target)
            if max((x1 - x0) / 2.0, (y1 - y0) / 2.0) > fill:
                lo_d = mid
            else:
                hi_d = mid
        dist = hi_d
        # Re-aim at the projected centre (a shift in the image plane at the object's depth).
        x0, x1, y0, y1 = extent(dist, target)
        cx, cy = (x0 + x1) / 2.0, (y0 + y1) / 2.0
        target = [target[i] + dist * (cx * t * aspect * right[i] + cy * t * up[i]) for i in range(3)]
    eye = [target[i] + dist * d[i] for i in range(3)]
    return {"width": width, "height": height, "eye": [round(c, 3) for c in eye],
            "target": [round(c, 3) for c in target], "up": [0, 1, 0], "fov_y_deg": fov_y_deg}


def write_camera(path, camera):
    import json
    with open(path, "w", encoding="utf-8") as f:
        f.write(json.dumps(camera) + "\n")


# ---- report ---------------------------------------------------------------------------------


def report(stats, name):
    lo, hi = stats["bbox"]
    print("%s: V=%d E=%d F=%d  V-E+F=%d  genus=%s  boundaries=%d  components=%d" % (
        name, stats["V"], stats["E"], stats["F"], stats["chi"], stats["genus"], stats["boundaries"],
        stats["components"]))
    print("  valence histogram: %s" % ", ".join("%d:%d" % kv for kv in stats["valence"].items()))
    print("  face sizes: %s  (non-quads: %d)" % (
        ", ".join("%d:%d" % kv for kv in stats["face_sizes"].items()), stats["non_quads"]))
    print("  bounding box: (%.3f, %.3f, %.3f) .. (%.3f, %.3f, %.3f)" % tuple(lo + hi))
    if "volume" in stats:
        print("  enclosed volume: %.4f (positive: normals point outward)" % stats["volume"])


def full_check(vertices, faces, name, closed=True, tags=(), intersections=False, subdivide=0):
    """check() + report() + optional self-intersection tests; exits with status 1 on failure."""
    try:
        stats = check(vertices, faces, closed=closed, name=name, tags=tags)
        report(stats, name)
        if intersections:
            v, f = vertices, faces
            for level in range(subdivide + 1):
                if level > 0:
                    v, f = catmull_clark(v, f)
                pts, tris = triangles_of(v, f)
                hits = self_intersections(pts, tris)
                what = "control mesh" if level == 0 else "Catmull-Clark level %d" % level
                if hits:
                    raise MeshError("%s: %s intersects itself (%d triangle pairs, e.g. %r)"
                                    % (name, what, len(hits), hits[0]))
                print("  no self-intersections: %s (%d triangles)" % (what, len(tris)))
        return stats
    except MeshError as e:
        print("INVALID: %s" % e, file=sys.stderr)
        sys.exit(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("obj")
    ap.add_argument("--open", action="store_true", help="allow boundary edges")
    ap.add_argument("--intersections", action="store_true", help="test for self-intersections")
    ap.add_argument("--subdivide", type=int, default=0,
                    help="also test this many Catmull-Clark levels for self-intersections")
    args = ap.parse_args()
    try:
        vertices, faces, tags = read_obj(args.obj)
    except MeshError as e:
        print("INVALID: %s" % e, file=sys.stderr)
        sys.exit(1)
    except (OSError, ValueError) as e:
        print("INVALID: %s: %s" % (args.obj, e), file=sys.stderr)
        sys.exit(1)
    full_check(vertices, faces, args.obj, closed=not args.open, tags=tags,
               intersections=args.intersections or args.subdivide > 0, subdivide=args.subdivide)


if __name__ == "__main__":
    main()
