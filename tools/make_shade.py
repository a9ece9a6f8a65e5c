#!/usr/bin/env python3
"""The perforated lamp shade of `lamp` at any tessellation: the same surface, more triangles.

Each of the 312 triangles of `make_assets.py`'s shade is cut into n x n triangles in its own
plane, so the surface, its holes and every shadow it casts stay the same while the triangle
count grows as 312 n^2. Vertices on an edge are computed once from the edge's two ends (in one
order), so neighbouring triangles share them exactly and no crack opens between them.

    python3 tools/make_shade.py --subdivide 26 --out scenes/models/shade-fine.glb
    python3 tools/make_shade.py --ladder 1,4,16,64 --dir /tmp/shades   # + a scene file each

`--ladder` writes `shade-N.glb` and `lamp-N.toml` (the bundled `lamp` scene with that shade)
for each N, the family that `docs/results.md`'s scaling table is measured on.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_assets  # noqa: E402  (the shade and the glTF writer)


def subdivide(mesh, n):
    """Every triangle of `mesh` cut into n^2 in its plane (barycentric grid), outward winding kept."""
    out = make_assets.Mesh()
    corner = {}
    edge = {}
    inner = {}

    def corner_vertex(i):
        if i not in corner:
            corner[i] = out.add_vertex(mesh.positions[i])
        return corner[i]

    def edge_vertex(i, j, k):
        # The k-th of n - 1 inner points of edge (i, j), counted from the lower index.
        if i > j:
            i, j, k = j, i, n - k
        key = (i, j, k)
        if key not in edge:
            a, b = mesh.positions[i], mesh.positions[j]
            edge[key] = out.add_vertex(tuple(a[c] + (b[c] - a[c]) * k / n for c in range(3)))
        return edge[key]

    for t, (a, b, c) in enumerate(mesh.triangles):
        pa, pb, pc = (mesh.positions[v] for v in (a, b, c))

        def vertex(u, v):
            # The point a + u (b - a) / n + v (c - a) / n, 0 <= u + v <= n.
            w = n - u - v
            if (u, v) == (0, 0):
                return corner_vertex(a)
            if (u, v) == (n, 0):
                return corner_vertex(b)
            if (u, v) == (0, n):
                return corner_vertex(c)
            if v == 0:
                return edge_vertex(a, b, u)
            if u == 0:
                return edge_vertex(a, c, v)
            if w == 0:
                return edge_vertex(b, c, v)
            key = (t, u, v)
            if key not in inner:
                inner[key] = out.add_vertex(
                    tuple(pa[i] + (pb[i] - pa[i]) * u / n + (pc[i] - pa[i]) * v / n for i in range(3)))
            return inner[key]

        for v in range(n):
            for u in range(n - v):
                out.triangles.append((vertex(u, v), vertex(u + 1, v), vertex(u, v + 1)))
                if u + v + 1 < n:
                    out.triangles.append((vertex(u + 1, v), vertex(u + 1, v + 1), vertex(u, v + 1)))
    return out


def lamp_scene(shade_file):
    """The bundled `lamp` scene with its shade read from `shade_file`."""
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "scenes", "lamp.toml")) as f:
        text = f.read()
    assert 'file      = "models/shade.obj"' in text
    return text.replace('file      = "models/shade.obj"', 'file      = "%s"' % shade_file)


def write(path, data):
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--subdivide", type=int, help="cut each triangle into N x N")
    p.add_argument("--out", help="the .glb to write (with --subdivide)")
    p.add_argument("--ladder", help="comma-separated N: shade-N.glb and lamp-N.toml each, in --dir")
    p.add_argument("--dir", help="the folder for --ladder")
    a = p.parse_args(argv)
    base = make_assets.make_shade()
    jobs = []
    if a.subdivide:
        if not a.out:
            p.error("--subdivide needs --out")
        jobs.append((a.subdivide, a.out, None))
    if a.ladder:
        if not a.dir:
            p.error("--ladder needs --dir")
        os.makedirs(a.dir, exist_ok=True)
        for n in (int(x) for x in a.ladder.split(",")):
            glb = os.path.join(a.dir, "shade-%d.glb" % n)
            jobs.append((n, glb, os.path.join(a.dir, "lamp-%d.toml" % n)))
    if not jobs:
        p.error("nothing to do: give --subdivide N --out FILE or --ladder N,... --dir DIR")
    for n, glb, toml in jobs:
        if n < 1:
            p.error("N must be at least 1")
        mesh = subdivide(base, n)
        assert len(mesh.triangles) == len(base.triangles) * n * n
        make_assets.check_outward(mesh, mesh.triangles, (0.0, 0.0, 0.0))
        write(glb, make_assets.encode_glb(mesh, "perforated lamp shade, each triangle cut into %dx%d" % (n, n)))
        print("%s: %d vertices, %d triangles" % (glb, len(mesh.positions), len(mesh.triangles)))
        if toml:
            # The mesh's path relative to the scene file's folder.
            write(toml, lamp_scene(os.path.basename(glb)).encode())
            print(toml)


if __name__ == "__main__":
    main(sys.argv[1:])
