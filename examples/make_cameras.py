#!/usr/bin/env python3
"""Makes examples/<name>.camera.json for every example mesh: a 640 x 480, 40-degree look-at view
(Aspect's camera JSON, DESIGN.md section 5: world right-handed, looking from eye to target, +y up)
from a three-quarter direction, at the distance at which the Catmull-Clark-smoothed object spans
about 70% of the frame, aimed at the centre of its projection. The fish is seen from the side,
front and above.

Standard library only; run after the make_*.py scripts, from anywhere:
    python3 examples/make_cameras.py
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import objcheck  # noqa: E402

# Direction from the object toward the eye.
VIEWS = {
    "cube": (1.0, 0.75, 1.4),     # front-right, above
    "torus": (0.7, 0.9, 1.3),     # the ring lies in the x-z plane: from above, so the hole shows
    "genus2": (0.45, 1.0, 1.25),  # the slab lies in the x-z plane: from above, both holes show
    "fish": (0.85, 0.5, 1.3),     # the fish's +z side, toward the nose (+x), a little above
}


def main():
    for name, direction in VIEWS.items():
        vertices, faces, _ = objcheck.read_obj(os.path.join(HERE, name + ".obj"))
        camera = objcheck.frame_camera(vertices, faces, direction)
        path = os.path.join(HERE, name + ".camera.json")
        objcheck.write_camera(path, camera)
        print("%s: %s" % (os.path.basename(path), camera))


if __name__ == "__main__":
    main()
