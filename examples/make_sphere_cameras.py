#!/usr/bin/env python3
"""Makes the cameras of the report's synthetic "sphere experiment" (Grimm, section 8.1, Figures 12
and 13) in examples/sphere-experiment/:

- snapshots/NN.camera.json, NN = 01..28: the 28 snapshots of examples/bumpy-sphere.obj, 260 x 190
  pixels, "placed by hand to simulate holding a real camera". They come from the hand-written
  SNAPSHOTS table below (azimuth, elevation, distance from the origin, a small aiming error, a
  little roll), not from a formula, so they are irregular, like a person walking round the object
  with a camera: high, at eye level, crouching, and lying on the floor looking up.
- novel/NAME.camera.json: views between the snapshots, for rendering the reconstruction.
- torus-inside.camera.json, torus-through-hole.camera.json: examples/torus.obj seen from the
  centre of its hole and through the hole from outside.

For each camera the field of view is the narrowest whole or half degree at which the object's
bounding sphere (radius OBJECT_RADIUS about the origin; make_bumpy_sphere.py makes the limit
surface fit inside it) projects to at most FILL of the frame's half-height and half-width, so the
object fills most of the frame and is never cut off; the margin left is printed.

It checks and prints, and exits with status 1 if one fails:
- that every camera lies inside the room that surrounds the object (the synthetic scene of
  core/src/scene/environment.cpp: floor y = -3 with a mirror under the object, ceiling 4.5, walls
  x = +-5, z = -7 (the windows) and z = 5, a palm tree arching over the object from behind on the
  right, two floor lamps in front), at least 0.5 from the palm's trunk and fronds and the lamps,
  and that these hide at most 1% of the sight lines to the object (a sphere of radius 1.035);
- the worst gap in the snapshots' coverage of the sphere of directions: over 20000 directions,
  the angle to the nearest snapshot's eye direction (it must be at most 35 degrees);
- each novel view's angle to its nearest snapshot (it must be 10 to 25 degrees).

Standard library only; run from anywhere:  python3 examples/make_sphere_cameras.py
"""

import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "sphere-experiment")

WIDTH, HEIGHT = 260, 190
OBJECT_RADIUS = 1.15  # the bumpy sphere's limit surface lies within this distance of the origin
FILL = 0.86           # the bounding sphere spans at most this fraction of the frame's half-sizes

# Directions: azimuth in degrees from +z toward +x (0 = +z, 90 = +x, 180 = -z toward the windows,
# -90 = -x toward the patterned wall), elevation in degrees above the horizontal. The eye is at
# `dist` from the origin along that direction; it aims at `aim` (an aiming error, near the
# origin); `roll` turns the camera about its view axis (degrees; positive leans the camera's top
# to the right, so the picture turns anticlockwise).
#          name   az     el    dist   aim                      roll
SNAPSHOTS = [
    # From above: standing on a step ladder, looking down past the palm's fronds.
    ("01", -52.0, 74.0, 4.05, (0.04, -0.06, 0.10), 0.0),
    ("02", 22.0, 62.0, 3.90, (-0.10, 0.05, 0.02), 3.5),
    ("03", -175.0, 59.0, 3.70, (0.06, 0.00, -0.12), -2.0),
    # Standing, looking down.
    ("04", 8.0, 37.0, 3.60, (0.00, 0.08, 0.05), 0.0),
    ("05", 57.0, 30.0, 3.30, (0.12, -0.04, 0.00), -4.0),
    ("06", 104.0, 42.0, 4.00, (-0.05, 0.10, 0.07), 0.0),
    ("07", 163.0, 34.0, 4.00, (0.03, -0.09, -0.05), 2.5),
    ("08", -148.0, 41.0, 3.80, (0.09, 0.04, 0.11), 0.0),
    ("09", -96.0, 32.0, 3.50, (-0.07, -0.02, -0.13), 5.0),
    ("10", -50.0, 46.0, 3.20, (0.02, 0.12, 0.03), 0.0),
    # At the object's height, walking round it.
    ("11", 2.0, 7.0, 4.15, (-0.04, 0.03, 0.00), 0.0),
    ("12", 33.0, -6.0, 3.70, (0.08, 0.00, -0.06), -3.0),
    ("13", 76.0, 11.0, 4.00, (0.00, -0.11, 0.04), 0.0),
    ("14", 147.0, 6.0, 3.90, (-0.13, 0.02, 0.05), 1.5),
    ("15", 191.0, -9.0, 4.20, (0.05, 0.07, 0.00), 0.0),
    ("16", -134.0, 14.0, 3.60, (0.00, -0.05, 0.10), -2.5),
    ("17", -101.0, -11.0, 4.00, (0.10, 0.06, -0.03), 0.0),
    ("18", -58.0, 4.0, 3.40, (-0.06, -0.08, 0.09), 4.0),
    ("19", 107.0, -14.0, 3.55, (0.04, 0.10, -0.10), 0.0),
    # Crouching, looking up.
    ("20", 14.0, -34.0, 3.40, (-0.11, 0.05, 0.04), 0.0),
    ("21", 71.0, -41.0, 3.50, (0.03, -0.03, 0.12), -5.0),
    ("22", 128.0, -37.0, 3.30, (0.07, 0.09, 0.00), 0.0),
    ("23", 176.0, -29.0, 3.80, (0.00, -0.07, -0.08), 3.0),
    ("24", -121.0, -39.0, 3.60, (-0.09, 0.00, 0.06), 0.0),
    ("25", -52.0, -31.0, 3.05, (0.05, 0.11, -0.04), -1.5),
    # Lying on the floor (beside the mirror), looking up.
    ("26", 42.0, -57.0, 3.10, (0.08, -0.05, 0.06), 0.0),
    ("27", 162.0, -59.0, 3.05, (-0.04, 0.06, -0.10), 2.0),
    ("28", -82.0, -56.0, 3.10, (0.10, 0.02, 0.00), -3.5),
]

# Novel views: between snapshots, named for where they are.
#        name                 az     el    dist   aim                   roll
NOVEL = [
    ("front-high", 2.0, 50.0, 3.70, (0.0, 0.0, 0.0), 0.0),
    ("right-front", 55.0, 10.0, 3.80, (0.0, 0.0, 0.0), 0.0),
    ("back-left-low", -158.0, -14.0, 3.80, (0.0, 0.0, 0.0), 0.0),
    ("left-low", -74.0, -24.0, 3.60, (0.0, 0.0, 0.0), 0.0),
    ("right-back-high", 145.0, 47.0, 3.80, (0.0, 0.0, 0.0), 0.0),
    ("under-front", 0.0, -52.0, 3.20, (0.0, 0.0, 0.0), 0.0),
]

# The torus (examples/torus.obj: around the y axis in the x-z plane, major radius 1.0, tube 0.4,
# so its hole has radius 0.6). Views a light slab cannot show: from inside the hole, and through it.
TORUS_INSIDE = {"width": 320, "height": 240, "eye": [0.0, 0.05, 0.0], "target": [1.0, 0.0, 0.0],
                "up": [0.0, 1.0, 0.0], "fov_y_deg": 84.0}
TORUS_THROUGH = ("torus-through-hole", -40.0, 40.0, 3.80, (0.0, -0.1, 0.0), 0.0)
TORUS_RADIUS = 1.45  # the torus's bounding sphere (1.0 + 0.4, and a little)

# The room itself, as in the report's Figure 11 (for `aspect synth --room`): from the back
# corner, high, looking down past the object toward the windows.
ROOM_OVERVIEW = {"width": 480, "height": 360, "eye": [1.5, 2.5, 4.6], "target": [-0.3, -0.5, -3.0],
                 "up": [0.0, 1.0, 0.0], "fov_y_deg": 75.0}

# The room (core/src/scene/environment.cpp): cameras must stay inside ROOM_BOX.
ROOM_BOX = ((-4.6, 4.6), (-2.7, 4.1), (-6.6, 4.6))
TRUNK = ((3.2, -3.0, -2.2), (3.0, 2.8, -1.6), (0.5, 2.6, -0.3))  # quadratic Bezier base, control, crown
TRUNK_RADIUS = 0.16
FRONDS = 7
LAMPS = [(-2.4, -2.55, 2.2), (2.4, -2.55, 2.2)]  # floor lamp centres; about 0.45 across


# ---- vectors --------------------------------------------------------------------------------


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def mul(s, a):
    return tuple(s * x for x in a)


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    return mul(1.0 / norm(a), a)


def angle_deg(a, b):
    return math.degrees(math.acos(max(-1.0, min(1.0, dot(unit(a), unit(b))))))


def direction(az, el):
    a, e = math.radians(az), math.radians(el)
    return (math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a))


# ---- cameras --------------------------------------------------------------------------------


def basis(eye, target, up):
    f = unit(sub(target, eye))
    r = unit(cross(f, up))
    return f, r, cross(r, f)


def sphere_extent(eye, target, up, centre, radius):
    """Largest |x| and |y| (in tan units of the image plane) of the sphere's silhouette."""
    f, r, u = basis(eye, target, up)
    c = unit(sub(centre, eye))
    alpha = math.asin(min(1.0, radius / norm(sub(centre, eye))))
    e1 = unit(cross(c, u if abs(dot(c, u)) < 0.9 else r))
    e2 = cross(c, e1)
    mx = my = 0.0
    for k in range(720):
        phi = 2.0 * math.pi * k / 720
        around = add(mul(math.cos(phi), e1), mul(math.sin(phi), e2))
        w = add(mul(math.cos(alpha), c), mul(math.sin(alpha), around))
        z = dot(w, f)
        mx = max(mx, abs(dot(w, r) / z))
        my = max(my, abs(dot(w, u) / z))
    return mx, my


def make_camera(az, el, dist, aim, roll, width=WIDTH, height=HEIGHT, radius=OBJECT_RADIUS):
    eye = mul(dist, direction(az, el))
    target = tuple(aim)
    f, r, u = basis(eye, target, (0.0, 1.0, 0.0))
    t = math.radians(roll)
    up = add(mul(math.cos(t), u), mul(math.sin(t), r))  # positive roll tilts the top to the right
    mx, my = sphere_extent(eye, target, up, (0.0, 0.0, 0.0), radius)
    aspect = width / float(height)
    need = max(my, mx / aspect) / FILL  # tan(fov_y / 2)
    fov = math.ceil(2.0 * math.degrees(math.atan(need)) * 2.0) / 2.0
    tan_half = math.tan(math.radians(fov) / 2.0)
    margin = 1.0 - max(my / tan_half, mx / (tan_half * aspect))  # fraction of the half-size left free
    cam = {"width": width, "height": height, "eye": [round(c, 4) for c in eye],
           "target": [round(c, 4) for c in target], "up": [round(c, 4) for c in up],
           "fov_y_deg": fov}
    return cam, margin


def write_camera(path, camera):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as out:
        out.write(json.dumps(camera) + "\n")


# ---- the room -------------------------------------------------------------------------------


def trunk_at(s):
    b, c, k = TRUNK
    return tuple((1 - s) ** 2 * b[i] + 2 * s * (1 - s) * c[i] + s * s * k[i] for i in range(3))


def trunk_points(n=200):
    return [trunk_at(i / float(n)) for i in range(n + 1)]


def frond_quads():
    """The fronds as parallelograms (origin, edge u, edge v), as the room builds them."""
    crown = TRUNK[2]
    quads = []
    for i in range(FRONDS):
        a = 2.0 * math.pi * (i + 0.3) / FRONDS
        out = (math.cos(a), 0.0, math.sin(a))
        across = unit(cross((0.0, 1.0, 0.0), out))
        rising = add(mul(1.3, out), (0.0, 0.25, 0.0))
        drooping = add(mul(1.1, out), (0.0, -0.55, 0.0))
        quads.append((sub(crown, mul(0.18, across)), rising, mul(0.36, across)))
        quads.append((sub(add(crown, rising), mul(0.18, across)), drooping, mul(0.36, across)))
    return quads


def segment_hits_quad(p, q, quad):
    o, eu, ev = quad
    n = cross(eu, ev)
    d = sub(q, p)
    den = dot(n, d)
    if abs(den) < 1e-12:
        return False
    t = dot(n, sub(o, p)) / den
    if not 0.0 < t < 1.0:
        return False
    x = sub(add(p, mul(t, d)), o)
    # Solve x = a eu + b ev in the plane.
    uu, uv, vv = dot(eu, eu), dot(eu, ev), dot(ev, ev)
    xu, xv = dot(x, eu), dot(x, ev)
    det = uu * vv - uv * uv
    a = (xu * vv - xv * uv) / det
    b = (xv * uu - xu * uv) / det
    return 0.0 <= a <= 1.0 and 0.0 <= b <= 1.0


def segment_distance(p, q, x):
    d = sub(q, p)
    t = max(0.0, min(1.0, dot(sub(x, p), d) / dot(d, d)))
    return norm(sub(add(p, mul(t, d)), x))


def segments_distance(p, q, a, b, steps=12):
    return min(segment_distance(p, q, add(a, mul(k / float(steps), sub(b, a)))) for k in range(steps + 1))


def occlusion(eye, radius, samples=400):
    """Fraction of sight lines from the eye to points of the visible half of a sphere about the
    origin (radius `radius`) that a frond, the trunk or a floor lamp crosses."""
    quads = frond_quads()
    trunk = [trunk_at(i / 14.0) for i in range(15)]
    golden = math.pi * (3.0 - math.sqrt(5.0))
    hidden = total = 0
    for i in range(2 * samples):
        y = 1.0 - 2.0 * (i + 0.5) / (2 * samples)
        s = math.sqrt(1.0 - y * y)
        n = (s * math.cos(golden * i), y, s * math.sin(golden * i))
        if dot(n, sub(eye, mul(radius, n))) <= 0.0:
            continue
        p = mul(radius, n)
        total += 1
        blocked = any(segment_hits_quad(eye, p, qd) for qd in quads)
        if not blocked:
            for k in range(14):
                if segments_distance(eye, p, trunk[k], trunk[k + 1]) < TRUNK_RADIUS:
                    blocked = True
                    break
        if not blocked:
            blocked = any(segment_distance(eye, p, lamp) < 0.3 for lamp in LAMPS)
        hidden += blocked
    return hidden / float(total)


def room_report(eye, radius):
    inside = all(lo <= c <= hi for c, (lo, hi) in zip(eye, ROOM_BOX))
    trunk_gap = min(norm(sub(eye, p)) for p in trunk_points()) - TRUNK_RADIUS
    lamp_gap = min(norm(sub(eye, lamp)) for lamp in LAMPS)
    frond_gap = min(norm(sub(eye, add(o, add(mul(a / 20.0, eu), mul(b / 4.0, ev)))))
                    for o, eu, ev in frond_quads() for a in range(21) for b in range(5))
    return inside, min(trunk_gap, frond_gap, lamp_gap), occlusion(eye, radius)


# ---- coverage -------------------------------------------------------------------------------


def fibonacci(n):
    golden = math.pi * (3.0 - math.sqrt(5.0))
    for i in range(n):
        y = 1.0 - 2.0 * (i + 0.5) / n
        s = math.sqrt(1.0 - y * y)
        yield (s * math.cos(golden * i), y, s * math.sin(golden * i))


def coverage(eyes, n=20000):
    """(worst, mean, worst direction): over n directions, the angle to the nearest eye direction."""
    dirs = [unit(e) for e in eyes]
    worst, worst_d, total = -1.0, None, 0.0
    for d in fibonacci(n):
        c = max(dot(d, e) for e in dirs)
        a = math.degrees(math.acos(max(-1.0, min(1.0, c))))
        total += a
        if a > worst:
            worst, worst_d = a, d
    return worst, total / n, worst_d


def az_el(d):
    d = unit(d)
    return math.degrees(math.atan2(d[0], d[2])), math.degrees(math.asin(d[1]))


# ---- main -----------------------------------------------------------------------------------


def main():
    problems = []
    print("snapshots (%d x %d), bounding sphere %.2f, fill %.2f:" % (WIDTH, HEIGHT, OBJECT_RADIUS, FILL))
    print("  name   az     el    dist  fov_y  margin  room  clearance  hidden")
    eyes = []
    for name, az, el, dist, aim, roll in SNAPSHOTS:
        cam, margin = make_camera(az, el, dist, aim, roll)
        inside, clearance, hidden = room_report(cam["eye"], OBJECT_RADIUS * 0.9)
        eyes.append(cam["eye"])
        print("  %s  %7.1f %6.1f  %4.2f  %5.1f  %5.1f%%  %-4s  %6.2f    %5.1f%%" % (
            name, az, el, dist, cam["fov_y_deg"], 100 * margin, "ok" if inside else "OUT", clearance,
            100 * hidden))
        if not inside or clearance < 0.5 or hidden > 0.01 or margin < 0.03:
            problems.append(name)
        write_camera(os.path.join(OUT, "snapshots", name + ".camera.json"), cam)

    worst, mean, where = coverage(eyes)
    waz, wel = az_el(where)
    print("coverage: every direction is within %.1f degrees of a snapshot's eye direction "
          "(mean %.1f; worst at azimuth %.0f, elevation %.0f)" % (worst, mean, waz, wel))
    if worst > 35.0:
        problems.append("coverage")
    nearest_pair = min(angle_deg(eyes[i], eyes[j]) for i in range(len(eyes)) for j in range(i))
    print("closest two snapshots: %.1f degrees apart" % nearest_pair)

    print("novel views:")
    for name, az, el, dist, aim, roll in NOVEL:
        cam, margin = make_camera(az, el, dist, aim, roll)
        inside, clearance, hidden = room_report(cam["eye"], OBJECT_RADIUS * 0.9)
        angles = sorted((angle_deg(cam["eye"], e), SNAPSHOTS[k][0]) for k, e in enumerate(eyes))
        print("  %-16s az %6.1f el %5.1f dist %4.2f fov %4.1f margin %4.1f%% room %s clearance %4.2f"
              " hidden %4.1f%%: nearest snapshot %s at %.1f degrees (next %s at %.1f)" % (
                  name, az, el, dist, cam["fov_y_deg"], 100 * margin, "ok" if inside else "OUT",
                  clearance, 100 * hidden, angles[0][1], angles[0][0], angles[1][1], angles[1][0]))
        if (not inside or clearance < 0.5 or hidden > 0.01 or margin < 0.03
                or not 10.0 <= angles[0][0] <= 25.0):
            problems.append(name)
        write_camera(os.path.join(OUT, "novel", name + ".camera.json"), cam)

    print("torus views:")
    write_camera(os.path.join(OUT, "torus-inside.camera.json"), TORUS_INSIDE)
    print("  torus-inside: %s" % json.dumps(TORUS_INSIDE))
    name, az, el, dist, aim, roll = TORUS_THROUGH
    cam, margin = make_camera(az, el, dist, aim, roll, width=320, height=240, radius=TORUS_RADIUS)
    write_camera(os.path.join(OUT, name + ".camera.json"), cam)
    inside, clearance, hidden = room_report(cam["eye"], 1.0)
    print("  %s: %s  (margin %.1f%%, room %s, clearance %.2f, hidden %.1f%%)" % (
        name, json.dumps(cam), 100 * margin, "ok" if inside else "OUT", clearance, 100 * hidden))
    if not inside or clearance < 0.5 or hidden > 0.01 or margin < 0.03:
        problems.append(name)

    write_camera(os.path.join(OUT, "room-overview.camera.json"), ROOM_OVERVIEW)
    print("room overview: %s" % json.dumps(ROOM_OVERVIEW))

    if problems:
        print("PROBLEMS: %s" % ", ".join(problems), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
