#!/usr/bin/env python3
"""`stage` lit by N spotlights: the same room, the same occluders, more lights.

The bundled `stage` (a column and a ball in haze, a floor and a back wall) with its three lights
replaced by N spots hung on a bar across the stage at 5.6 m, each aimed at the floor between the
column and the ball, with the two gobos of `stage` alternating. Every spot's cone crosses the
view and the occluders, so a pixel's ray meets most of the N beams and the light beams' cost per
pixel is measured against the number of lights. The total intensity is 300 W/sr, split evenly,
so the picture's brightness stays about the same at every N.

    python3 tools/make_lights.py --ladder 1,2,4,8 --dir /tmp/lights   # stage-lights-N.toml each

The scene files name the bundled textures and the column by absolute path, so they can live in
any folder. docs/results.md's table of cost against the number of lights is measured on them.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_shade import write  # noqa: E402  (atomic: a temporary file, then renamed)

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.normpath(os.path.join(HERE, "..", "scenes"))
GOBOS = ("textures/gobo.png", "textures/lamp_pattern.png")
TOTAL_INTENSITY = 300.0  # W/sr, the sum over the spots


def spot(i, n):
    """The i-th of n spots: on a bar from x = -2.4 m to 2.4 m, aimed at the stage's middle."""
    x = 0.0 if n == 1 else -2.4 + 4.8 * i / (n - 1)
    position = (x, 5.6, 1.0)
    target = (0.4 * x, 0.0, -1.2)
    direction = tuple(t - p for t, p in zip(target, position))
    power = TOTAL_INTENSITY / n
    return (
        "[[lights]]\n"
        'type      = "spot"\n'
        "position  = [%.4f, %.4f, %.4f]\n" % position
        + "direction = [%.4f, %.4f, %.4f]\n" % direction
        + "intensity = [%.4f, %.4f, %.4f]\n" % (power, power * (0.9 if i % 2 else 1.0), power * (0.7 if i % 2 else 1.0))
        + "cone_deg  = 18.0\n"
        "edge_deg  = 3.0\n"
        'light_map = "%s"\n' % os.path.join(SCENES, GOBOS[i % 2])
    )


def stage_scene(n):
    """`scenes/stage.toml` with its lights replaced by n spots and its assets named absolutely."""
    with open(os.path.join(SCENES, "stage.toml")) as f:
        text = f.read()
    head, rest = text.split("[[lights]]", 1)
    # The comment above the first light describes stage's own spot: drop it.
    lines = head.rstrip("\n").split("\n")
    while lines and lines[-1].startswith("#"):
        lines.pop()
    head = "\n".join(lines) + "\n\n"
    objects = rest[rest.index("# The stage floor"):]
    assert 'file       = "models/column.glb"' in objects
    objects = objects.replace('"models/column.glb"', '"%s"' % os.path.join(SCENES, "models", "column.glb"))
    header = "# `stage` lit by %d spotlight(s) (tools/make_lights.py).\n" % n
    return header + head + "\n".join(spot(i, n) for i in range(n)) + "\n" + objects


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ladder", required=True, help="comma-separated N: stage-lights-N.toml each, in --dir")
    p.add_argument("--dir", required=True, help="the folder to write into")
    a = p.parse_args(argv)
    os.makedirs(a.dir, exist_ok=True)
    for n in (int(x) for x in a.ladder.split(",")):
        if not 1 <= n <= 16:
            p.error("N must be 1 to 16 (the fragment path's most lights)")
        path = os.path.join(a.dir, "stage-lights-%d.toml" % n)
        write(path, stage_scene(n).encode())
        print(path)


if __name__ == "__main__":
    main(sys.argv[1:])
