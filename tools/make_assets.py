#!/usr/bin/env python3
"""Generate the small, deterministic asset files used by airlight's scenes.

Usage (from the repository root):

    python3 tools/make_assets.py           # write every asset, then verify it
    python3 tools/make_assets.py --check   # only verify the files already on disk

Only the Python standard library is used (struct, zlib, json, math, ...).
The output is byte-for-byte deterministic: there is no randomness, no
timestamps, and JSON is written with fixed key order and separators.

Conventions: metres, +y up.
  * PNG: 8-bit sRGB-encoded RGB (colour type 2), row 0 is the top of the image,
    every row uses filter type 0 (None).
  * glTF 2.0 binary (.glb): one scene -> one node -> one mesh -> one primitive
    with POSITION (float32 VEC3, exact min/max) and uint32 indices, mode 4
    (triangles), counter-clockwise winding seen from outside.
  * Wavefront OBJ: `v x y z` and 1-based `f a b c` triangle lines.
"""

import json
import math
import os
import struct
import sys
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TEXTURES = os.path.join("scenes", "textures")
MODELS = os.path.join("scenes", "models")


# ---------------------------------------------------------------------------
# Small vector helpers
# ---------------------------------------------------------------------------

def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def tri_normal(p, tri):
    """Unnormalised geometric normal of triangle `tri` (indices into p), CCW."""
    a, b, c = (p[i] for i in tri)
    return cross(sub(b, a), sub(c, a))


def tri_centroid(p, tri):
    a, b, c = (p[i] for i in tri)
    return ((a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3)


def signed_volume(p, tris):
    """Signed volume of a closed mesh; positive when triangles wind CCW seen from outside."""
    return sum(dot(p[a], cross(p[b], p[c])) for a, b, c in tris) / 6.0


# ---------------------------------------------------------------------------
# PNG writing and reading
# ---------------------------------------------------------------------------

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_chunk(kind, data):
    """One PNG chunk: length, type, data, CRC-32 over type + data."""
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def encode_png(width, height, pixels):
    """Encode an 8-bit RGB image. `pixels[y][x]` is an (r, g, b) tuple, y = 0 is the top row."""
    assert len(pixels) == height and all(len(row) == width for row in pixels)
    raw = bytearray()
    for row in pixels:
        raw.append(0)  # filter type 0 (None) for every scanline
        for r, g, b in row:
            assert 0 <= r <= 255 and 0 <= g <= 255 and 0 <= b <= 255
            raw += bytes((r, g, b))
    # width, height, bit depth 8, colour type 2 (RGB), compression 0, filter 0, no interlace
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (PNG_SIGNATURE
            + png_chunk(b"IHDR", ihdr)
            + png_chunk(b"sRGB", bytes((0,)))  # rendering intent: perceptual; marks data as sRGB
            + png_chunk(b"IDAT", zlib.compress(bytes(raw), 9))
            + png_chunk(b"IEND", b""))


def decode_png(data):
    """Tiny PNG decoder for the files this script writes (8-bit RGB, not interlaced).

    Verifies the signature and every chunk CRC, and undoes all five filter types.
    Returns (width, height, pixels) with pixels[y][x] = (r, g, b).
    """
    if data[:8] != PNG_SIGNATURE:
        raise ValueError("bad PNG signature")
    pos, idat, ihdr, seen_iend = 8, bytearray(), None, False
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        if zlib.crc32(kind + body) & 0xFFFFFFFF != crc:
            raise ValueError("CRC mismatch in chunk %r" % kind)
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            seen_iend = True
            pos += 12 + length
            break
        pos += 12 + length
    if ihdr is None or not seen_iend or pos != len(data):
        raise ValueError("missing IHDR/IEND or trailing bytes")
    width, height, depth, ctype, comp, filt, interlace = ihdr
    if (depth, ctype, comp, filt, interlace) != (8, 2, 0, 0, 0):
        raise ValueError("unsupported PNG format %r" % (ihdr,))
    raw = zlib.decompress(bytes(idat))
    stride, bpp = width * 3, 3
    if len(raw) != height * (stride + 1):
        raise ValueError("decompressed size %d != expected %d" % (len(raw), height * (stride + 1)))
    prev = bytearray(stride)
    pixels = []
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ftype == 0:
                pred = 0
            elif ftype == 1:
                pred = a
            elif ftype == 2:
                pred = b
            elif ftype == 3:
                pred = (a + b) // 2
            elif ftype == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                pred = a if (pa <= pb and pa <= pc) else (b if pb <= pc else c)
            else:
                raise ValueError("bad filter type %d" % ftype)
            line[i] = (line[i] + pred) & 0xFF
        pixels.append([tuple(line[3 * x:3 * x + 3]) for x in range(width)])
        prev = line
    return width, height, pixels


# ---------------------------------------------------------------------------
# Textures
# ---------------------------------------------------------------------------

def point_in_polygon(x, y, poly):
    """Even-odd rule point-in-polygon test in 2D."""
    inside = False
    n = len(poly)
    for k in range(n):
        x1, y1 = poly[k]
        x2, y2 = poly[(k + 1) % n]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if x < xc:
                inside = not inside
    return inside


# Gobo layout (pixel units, image y grows downwards).
GOBO_SIZE = 256
GOBO_RING_RADIUS = 84.0     # distance of the hole centres from the image centre
GOBO_HOLE_RADIUS = 17.0
GOBO_RING_PHASE_DEG = 15.0  # rotating the ring off the axes breaks mirror symmetry
GOBO_STAR_OUTER = 44.0
GOBO_STAR_INNER = 17.0
GOBO_MARK = (12, 28)        # orientation mark: square covering x, y in [12, 28)


def make_gobo():
    """256x256 theatre gobo: black plate, 6 round holes on a ring, a 5-pointed star
    pointing up in the centre, and a small square orientation mark near the top-left.

    The ring is rotated by 15 degrees so that, together with the upward star and the
    corner mark, the pattern has no left-right or top-bottom mirror symmetry.
    """
    n = GOBO_SIZE
    cx = cy = n / 2.0
    # Hole centres, angles measured counter-clockwise from +x with "up" = -image y.
    holes = []
    for k in range(6):
        a = math.radians(GOBO_RING_PHASE_DEG + 60.0 * k)
        holes.append((cx + GOBO_RING_RADIUS * math.cos(a), cy - GOBO_RING_RADIUS * math.sin(a)))
    # Star: 10 vertices alternating outer / inner radius, first point straight up.
    star = []
    for k in range(10):
        a = math.radians(90.0 + 36.0 * k)
        r = GOBO_STAR_OUTER if k % 2 == 0 else GOBO_STAR_INNER
        star.append((cx + r * math.cos(a), cy - r * math.sin(a)))
    white, black = (255, 255, 255), (0, 0, 0)
    m0, m1 = GOBO_MARK
    pixels = []
    for y in range(n):
        row = []
        for x in range(n):
            px, py = x + 0.5, y + 0.5  # sample at the pixel centre
            open_ = (m0 <= x < m1 and m0 <= y < m1)
            open_ = open_ or any((px - hx) ** 2 + (py - hy) ** 2 <= GOBO_HOLE_RADIUS ** 2
                                 for hx, hy in holes)
            open_ = open_ or point_in_polygon(px, py, star)
            row.append(white if open_ else black)
        pixels.append(row)
    return n, n, pixels


def make_orientation():
    """4x4 quadrant test image: TL red, TR green, BL blue, BR white (row 0 = top)."""
    quad = {(0, 0): (255, 0, 0), (1, 0): (0, 255, 0),
            (0, 1): (0, 0, 255), (1, 1): (255, 255, 255)}
    pixels = [[quad[(x // 2, y // 2)] for x in range(4)] for y in range(4)]
    return 4, 4, pixels


# Stained glass: 2 columns x 3 rows of 64x64 cells. Lead lines are centred on the
# cell boundaries: 4 px wide between panes, 2 px around the outer frame.
GLASS_W, GLASS_H, GLASS_CELL, GLASS_LEAD_HALF = 128, 192, 64, 2
GLASS_LEAD = (18, 16, 14)
GLASS_PANES = [  # row-major from the top-left
    [(200, 60, 60), (255, 176, 60)],    # deep red, amber
    [(60, 180, 80), (60, 90, 220)],     # green, blue
    [(150, 60, 200), (255, 240, 180)],  # violet, warm white-ish yellow
]


def make_stained_glass():
    """128x192 stained-glass light map: 2x3 coloured panes separated by dark lead."""
    pixels = []
    for y in range(GLASS_H):
        row = []
        for x in range(GLASS_W):
            # Distance (in whole pixels) from the nearest cell boundary, per axis.
            dx = min(x % GLASS_CELL, GLASS_CELL - 1 - x % GLASS_CELL)
            dy = min(y % GLASS_CELL, GLASS_CELL - 1 - y % GLASS_CELL)
            if dx < GLASS_LEAD_HALF or dy < GLASS_LEAD_HALF:
                row.append(GLASS_LEAD)
            else:
                row.append(GLASS_PANES[y // GLASS_CELL][x // GLASS_CELL])
        pixels.append(row)
    return GLASS_W, GLASS_H, pixels


LAMP_SIZE = 128
LAMP_RING_PERIOD = 12.0         # pixels between ring crests
LAMP_TINT = (255, 228, 184)     # warm white
LAMP_APERTURE = 62.0            # black outside this radius


def make_lamp_pattern():
    """128x128 warm concentric-ring gobo: narrow bright rings on a dark background,
    bright centre spot, black outside a circular aperture."""
    n = LAMP_SIZE
    c = n / 2.0
    pixels = []
    for y in range(n):
        row = []
        for x in range(n):
            r = math.hypot(x + 0.5 - c, y + 0.5 - c)
            if r > LAMP_APERTURE:
                v = 0.0
            else:
                # Raised cosine sharpened by a power: crests at r = 0, 12, 24, ...
                v = (0.5 + 0.5 * math.cos(2.0 * math.pi * r / LAMP_RING_PERIOD)) ** 3
                v = 0.03 + 0.97 * v
            row.append(tuple(int(round(t * v)) for t in LAMP_TINT))
        pixels.append(row)
    return n, n, pixels


# ---------------------------------------------------------------------------
# Mesh building
# ---------------------------------------------------------------------------

class Mesh:
    """Indexed triangle list. Pieces are appended with their own vertex offsets."""

    def __init__(self):
        self.positions = []
        self.triangles = []

    def add_vertex(self, p):
        self.positions.append(tuple(float(c) for c in p))
        return len(self.positions) - 1

    def add_quad(self, a, b, c, d):
        """Quad a-b-c-d in CCW order seen from outside, split along a-c."""
        self.triangles.append((a, b, c))
        self.triangles.append((a, c, d))


def check_outward(mesh, tris, centre):
    """Assert every triangle of a convex piece faces away from `centre`."""
    for t in tris:
        n = tri_normal(mesh.positions, t)
        assert dot(n, sub(tri_centroid(mesh.positions, t), centre)) > 0, t


def add_box(mesh, lo, hi):
    """Closed axis-aligned box (8 vertices, 12 triangles), outward CCW winding."""
    first = len(mesh.positions)
    base = []
    for k in range(8):  # vertex k has x from bit 0, y from bit 1, z from bit 2
        base.append(mesh.add_vertex((hi[0] if k & 1 else lo[0],
                                     hi[1] if k & 2 else lo[1],
                                     hi[2] if k & 4 else lo[2])))
    v = lambda x, y, z: base[x | (y << 1) | (z << 2)]
    start = len(mesh.triangles)
    mesh.add_quad(v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0))  # -x
    mesh.add_quad(v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1))  # +x
    mesh.add_quad(v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1))  # -y
    mesh.add_quad(v(0, 1, 0), v(0, 1, 1), v(1, 1, 1), v(1, 1, 0))  # +y
    mesh.add_quad(v(0, 0, 0), v(0, 1, 0), v(1, 1, 0), v(1, 0, 0))  # -z
    mesh.add_quad(v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1))  # +z
    centre = tuple((lo[i] + hi[i]) / 2 for i in range(3))
    check_outward(mesh, mesh.triangles[start:], centre)
    assert len(mesh.positions) - first == 8


def add_cylinder(mesh, radius, y0, y1, segments):
    """Closed cylinder about the y axis: side quads plus fan caps at both ends."""
    start = len(mesh.triangles)
    bottom, top = [], []
    for i in range(segments):
        a = 2.0 * math.pi * i / segments
        x, z = radius * math.cos(a), radius * math.sin(a)
        bottom.append(mesh.add_vertex((x, y0, z)))
        top.append(mesh.add_vertex((x, y1, z)))
    cb = mesh.add_vertex((0.0, y0, 0.0))
    ct = mesh.add_vertex((0.0, y1, 0.0))
    for i in range(segments):
        j = (i + 1) % segments
        # Angle grows from +x towards +z, i.e. clockwise seen from above (+y), so the
        # outward CCW order of a side quad is bottom_i, top_i, top_j, bottom_j.
        mesh.add_quad(bottom[i], top[i], top[j], bottom[j])
        mesh.triangles.append((ct, top[j], top[i]))        # top cap, faces +y
        mesh.triangles.append((cb, bottom[i], bottom[j]))  # bottom cap, faces -y
    check_outward(mesh, mesh.triangles[start:], (0.0, (y0 + y1) / 2, 0.0))


# Column dimensions (metres).
PLINTH_HALF, PLINTH_TOP = 0.3, 0.2
SHAFT_RADIUS, SHAFT_SEGMENTS = 0.2, 16
CAPITAL_HALF, CAPITAL_BOTTOM, CAPITAL_TOP = 0.275, 2.6, 2.8


def make_column():
    """Classical column on y = 0, centred on the y axis: plinth box, 16-sided shaft
    (with caps), capital box. Each piece is closed; all in one mesh."""
    m = Mesh()
    add_box(m, (-PLINTH_HALF, 0.0, -PLINTH_HALF), (PLINTH_HALF, PLINTH_TOP, PLINTH_HALF))
    add_cylinder(m, SHAFT_RADIUS, PLINTH_TOP, CAPITAL_BOTTOM, SHAFT_SEGMENTS)
    add_box(m, (-CAPITAL_HALF, CAPITAL_BOTTOM, -CAPITAL_HALF),
            (CAPITAL_HALF, CAPITAL_TOP, CAPITAL_HALF))
    return m


def column_expected_volume():
    shaft_area = 0.5 * SHAFT_SEGMENTS * SHAFT_RADIUS ** 2 * math.sin(2 * math.pi / SHAFT_SEGMENTS)
    return ((2 * PLINTH_HALF) ** 2 * PLINTH_TOP
            + shaft_area * (CAPITAL_BOTTOM - PLINTH_TOP)
            + (2 * CAPITAL_HALF) ** 2 * (CAPITAL_TOP - CAPITAL_BOTTOM))


# Lamp shade: UV sphere, bands counted from the top pole (band 0) downwards.
SHADE_RADIUS, SHADE_SEGMENTS, SHADE_BANDS = 0.35, 24, 12
SHADE_OPEN_BANDS = 2        # bottom bands removed entirely (open bottom)
SHADE_SOLID_TOP_BANDS = 1   # band 0 (the triangle fan round the top pole) has no holes


def shade_has_hole(i, j):
    """Regular hole pattern: one quad in three is removed in each perforated band,
    shifting by two columns per band (diagonal rows of holes touching at corners)."""
    return j >= SHADE_SOLID_TOP_BANDS and (i + 2 * j) % 3 == 0


def make_shade():
    """Perforated spherical lamp shade of radius 0.35 centred at the origin.

    24 longitude segments x 12 latitude bands; the bottom 2 bands are missing and a
    third of the quads in bands 1..9 are holes. Single-sided, outward CCW winding.
    """
    m = Mesh()
    r, ns, nb = SHADE_RADIUS, SHADE_SEGMENTS, SHADE_BANDS
    last_band = nb - SHADE_OPEN_BANDS  # bands 0 .. last_band-1 exist
    pole = m.add_vertex((0.0, r, 0.0))
    rings = {}  # rings[j][i]: vertex at polar angle pi*j/nb, azimuth 2*pi*i/ns
    for j in range(1, last_band + 1):
        phi = math.pi * j / nb
        rings[j] = []
        for i in range(ns):
            theta = 2.0 * math.pi * i / ns
            rings[j].append(m.add_vertex((r * math.sin(phi) * math.cos(theta),
                                          r * math.cos(phi),
                                          r * math.sin(phi) * math.sin(theta))))
    # Azimuth grows from +x towards +z (clockwise seen from above), so with j growing
    # downwards the outward CCW order of a quad is (i,j), (i+1,j), (i+1,j+1), (i,j+1).
    for i in range(ns):
        k = (i + 1) % ns
        if not shade_has_hole(i, 0):
            m.triangles.append((pole, rings[1][k], rings[1][i]))
    for j in range(1, last_band):
        for i in range(ns):
            if shade_has_hole(i, j):
                continue
            k = (i + 1) % ns
            m.add_quad(rings[j][i], rings[j][k], rings[j + 1][k], rings[j + 1][i])
    check_outward(m, m.triangles, (0.0, 0.0, 0.0))
    return m


# ---------------------------------------------------------------------------
# glTF binary and OBJ writing / reading
# ---------------------------------------------------------------------------

GLB_MAGIC, GLB_JSON, GLB_BIN = 0x46546C67, 0x4E4F534A, 0x004E4942
GL_FLOAT, GL_UNSIGNED_INT = 5126, 5125
GL_ARRAY_BUFFER, GL_ELEMENT_ARRAY_BUFFER = 34962, 34963


def encode_glb(mesh, name):
    """One-mesh, one-primitive glTF 2.0 binary with POSITION and uint32 indices."""
    pos_bytes = b"".join(struct.pack("<3f", *p) for p in mesh.positions)
    idx_bytes = b"".join(struct.pack("<3I", *t) for t in mesh.triangles)
    # min/max from the float32-rounded values so they match the buffer exactly.
    f32 = [struct.unpack("<3f", struct.pack("<3f", *p)) for p in mesh.positions]
    pmin = [min(p[c] for p in f32) for c in range(3)]
    pmax = [max(p[c] for p in f32) for c in range(3)]
    bin_data = pos_bytes + idx_bytes  # both parts are multiples of 4 bytes already
    doc = {
        "asset": {"version": "2.0", "generator": "airlight tools/make_assets.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": [
            {"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
        "accessors": [
            {"bufferView": 0, "componentType": GL_FLOAT, "count": len(mesh.positions),
             "type": "VEC3", "min": pmin, "max": pmax},
            {"bufferView": 1, "componentType": GL_UNSIGNED_INT,
             "count": 3 * len(mesh.triangles), "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos_bytes),
             "target": GL_ARRAY_BUFFER},
            {"buffer": 0, "byteOffset": len(pos_bytes), "byteLength": len(idx_bytes),
             "target": GL_ELEMENT_ARRAY_BUFFER},
        ],
        "buffers": [{"byteLength": len(bin_data)}],
    }
    json_data = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    json_data += b" " * (-len(json_data) % 4)   # JSON chunk padded with spaces
    bin_padded = bin_data + b"\0" * (-len(bin_data) % 4)  # BIN chunk padded with zeros
    total = 12 + 8 + len(json_data) + 8 + len(bin_padded)
    return (struct.pack("<III", GLB_MAGIC, 2, total)
            + struct.pack("<II", len(json_data), GLB_JSON) + json_data
            + struct.pack("<II", len(bin_padded), GLB_BIN) + bin_padded)


def decode_glb(data):
    """Parse and validate a .glb written by encode_glb. Returns (positions, triangles, doc)."""
    magic, version, total = struct.unpack("<III", data[:12])
    if magic != GLB_MAGIC or version != 2 or total != len(data):
        raise ValueError("bad GLB header (magic/version/length)")
    jlen, jtype = struct.unpack("<II", data[12:20])
    if jtype != GLB_JSON or jlen % 4:
        raise ValueError("first chunk is not a 4-aligned JSON chunk")
    doc = json.loads(data[20:20 + jlen].decode("utf-8"))
    off = 20 + jlen
    blen, btype = struct.unpack("<II", data[off:off + 8])
    if btype != GLB_BIN or blen % 4 or off + 8 + blen != total:
        raise ValueError("BIN chunk length/type inconsistent with file length")
    bin_data = data[off + 8:off + 8 + blen]
    if doc["asset"]["version"] != "2.0":
        raise ValueError("asset.version is not 2.0")
    if len(doc["meshes"]) != 1 or len(doc["meshes"][0]["primitives"]) != 1:
        raise ValueError("expected exactly one mesh with one primitive")
    scene = doc["scenes"][doc["scene"]]
    if [doc["nodes"][n].get("mesh") for n in scene["nodes"]] != [0]:
        raise ValueError("scene should have one node referencing mesh 0")
    if doc["buffers"][0]["byteLength"] > blen:
        raise ValueError("buffer.byteLength exceeds BIN chunk")
    prim = doc["meshes"][0]["primitives"][0]
    if prim.get("mode", 4) != 4:
        raise ValueError("primitive mode is not triangles")

    def view(acc_index, comp_type, acc_type, comp_count):
        acc = doc["accessors"][acc_index]
        if acc["componentType"] != comp_type or acc["type"] != acc_type:
            raise ValueError("accessor %d has unexpected type" % acc_index)
        bv = doc["bufferViews"][acc["bufferView"]]
        start = bv.get("byteOffset", 0) + acc.get("byteOffset", 0)
        nbytes = acc["count"] * comp_count * 4
        if nbytes != bv["byteLength"] or start + nbytes > doc["buffers"][0]["byteLength"]:
            raise ValueError("accessor %d count does not match its buffer view" % acc_index)
        return acc, bin_data[start:start + nbytes]

    pacc, praw = view(prim["attributes"]["POSITION"], GL_FLOAT, "VEC3", 3)
    iacc, iraw = view(prim["indices"], GL_UNSIGNED_INT, "SCALAR", 1)
    positions = [struct.unpack_from("<3f", praw, 12 * k) for k in range(pacc["count"])]
    flat = struct.unpack("<%dI" % iacc["count"], iraw)
    if iacc["count"] % 3:
        raise ValueError("index count is not a multiple of 3")
    if max(flat) >= pacc["count"]:
        raise ValueError("index out of range")
    pmin = [min(p[c] for p in positions) for c in range(3)]
    pmax = [max(p[c] for p in positions) for c in range(3)]
    if pmin != pacc["min"] or pmax != pacc["max"]:
        raise ValueError("POSITION min/max do not match the data")
    triangles = [tuple(flat[k:k + 3]) for k in range(0, len(flat), 3)]
    return positions, triangles, doc


def fmt(v):
    """Compact, deterministic decimal for OBJ output (6 decimals, no '-0')."""
    s = "%.6f" % v
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def encode_obj(mesh, comment):
    lines = ["# %s" % comment,
             "# generated by tools/make_assets.py: %d vertices, %d triangles"
             % (len(mesh.positions), len(mesh.triangles))]
    lines += ["v %s %s %s" % tuple(fmt(c) for c in p) for p in mesh.positions]
    lines += ["f %d %d %d" % (a + 1, b + 1, c + 1) for a, b, c in mesh.triangles]
    return ("\n".join(lines) + "\n").encode("ascii")


def decode_obj(data):
    """Read `v` and triangular `f` lines; check every index is in range."""
    positions, triangles = [], []
    for n, line in enumerate(data.decode("ascii").splitlines(), 1):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        if parts[0] == "v" and len(parts) == 4:
            positions.append(tuple(float(t) for t in parts[1:]))
        elif parts[0] == "f" and len(parts) == 4:
            triangles.append(tuple(int(t) - 1 for t in parts[1:]))
        else:
            raise ValueError("line %d: unexpected %r" % (n, line))
    for t in triangles:
        if not all(0 <= i < len(positions) for i in t):
            raise ValueError("face index out of range: %r" % (t,))
    return positions, triangles


# ---------------------------------------------------------------------------
# Asset table, writing, checking
# ---------------------------------------------------------------------------

def png_asset(builder):
    return lambda: encode_png(*builder())


ASSETS = [
    (os.path.join(TEXTURES, "gobo.png"), png_asset(make_gobo)),
    (os.path.join(TEXTURES, "orientation.png"), png_asset(make_orientation)),
    (os.path.join(TEXTURES, "stained_glass.png"), png_asset(make_stained_glass)),
    (os.path.join(TEXTURES, "lamp_pattern.png"), png_asset(make_lamp_pattern)),
    (os.path.join(MODELS, "column.glb"), lambda: encode_glb(make_column(), "column")),
    (os.path.join(MODELS, "column.obj"),
     lambda: encode_obj(make_column(), "classical column: plinth, 16-sided shaft, capital")),
    (os.path.join(MODELS, "shade.obj"),
     lambda: encode_obj(make_shade(), "perforated spherical lamp shade, r = 0.35, open bottom")),
]


def write_all():
    for rel, build in ASSETS:
        path = os.path.join(ROOT, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        data = build()
        with open(path, "wb") as f:
            f.write(data)
        print("wrote %-36s %7d bytes" % (rel, len(data)))


def read(rel):
    with open(os.path.join(ROOT, rel), "rb") as f:
        return f.read()


def expect(cond, msg):
    if not cond:
        raise AssertionError(msg)


def edge_balance(tris):
    """Count of directed edges with no opposite twin (0 for a closed, consistently wound mesh)."""
    edges = {}
    for a, b, c in tris:
        for e in ((a, b), (b, c), (c, a)):
            edges[e] = edges.get(e, 0) + 1
    return sum(1 for (a, b), n in edges.items() if n != 1 or edges.get((b, a)) != 1)


def check_png(rel, w, h):
    width, height, px = decode_png(read(rel))
    expect((width, height) == (w, h), "%s: size %dx%d, expected %dx%d" % (rel, width, height, w, h))
    return px


def check_all():
    # --- gobo: dimensions, mark present only at top-left, asymmetric, mostly black
    px = check_png(os.path.join(TEXTURES, "gobo.png"), GOBO_SIZE, GOBO_SIZE)
    n = GOBO_SIZE
    m0, m1 = GOBO_MARK
    for y in range(m0, m1):
        for x in range(m0, m1):
            expect(px[y][x] == (255, 255, 255), "gobo: mark pixel (%d,%d) not white" % (x, y))
            for mx, my, where in ((n - 1 - x, n - 1 - y, "bottom-right"),
                                  (n - 1 - x, y, "top-right"), (x, n - 1 - y, "bottom-left")):
                expect(px[my][mx] == (0, 0, 0), "gobo: %s mirror of mark is not black" % where)
    expect(any(px[y] != px[y][::-1] for y in range(n)), "gobo: left-right symmetric")
    expect(px != px[::-1], "gobo: top-bottom symmetric")
    # Mirror asymmetry without the mark too (the pattern itself is asymmetric).
    body = [[(0, 0, 0) if (m0 <= x < m1 and m0 <= y < m1) else px[y][x] for x in range(n)]
            for y in range(n)]
    expect(any(r != r[::-1] for r in body) and body != body[::-1],
           "gobo: pattern without mark is mirror symmetric")
    values = {p for row in px for p in row}
    expect(values == {(0, 0, 0), (255, 255, 255)}, "gobo: not pure black/white")
    open_frac = sum(p == (255, 255, 255) for row in px for p in row) / float(n * n)
    expect(open_frac < 0.3, "gobo: too open (%.3f)" % open_frac)
    expect(px[n // 2][n // 2] == (255, 255, 255), "gobo: centre (star) not open")
    print("ok  gobo.png          256x256, open fraction %.3f" % open_frac)

    # --- orientation quadrants
    px = check_png(os.path.join(TEXTURES, "orientation.png"), 4, 4)
    want = {(0, 0): (255, 0, 0), (3, 0): (0, 255, 0), (0, 3): (0, 0, 255), (3, 3): (255, 255, 255)}
    for y in range(4):
        for x in range(4):
            corner = (0 if x < 2 else 3, 0 if y < 2 else 3)
            expect(px[y][x] == want[corner], "orientation: pixel (%d,%d) = %r" % (x, y, px[y][x]))
    print("ok  orientation.png   4x4 quadrants R G / B W")

    # --- stained glass: panes in 60..255, lead dark, all six colours present
    px = check_png(os.path.join(TEXTURES, "stained_glass.png"), GLASS_W, GLASS_H)
    colours = set()
    for y in range(GLASS_H):
        for x in range(GLASS_W):
            p = px[y][x]
            if p == GLASS_LEAD:
                continue
            expect(all(60 <= c <= 255 for c in p), "stained glass: pane value %r out of range" % (p,))
            colours.add(p)
    expect(len(colours) == 6, "stained glass: %d pane colours" % len(colours))
    for row in range(3):
        for col in range(2):
            cy, cx = row * GLASS_CELL + GLASS_CELL // 2, col * GLASS_CELL + GLASS_CELL // 2
            expect(px[cy][cx] == GLASS_PANES[row][col], "stained glass: pane %d,%d" % (col, row))
    expect(px[GLASS_CELL][GLASS_CELL // 2] == GLASS_LEAD
           and px[GLASS_CELL - 2][GLASS_CELL // 2] == GLASS_LEAD
           and px[GLASS_CELL - 3][GLASS_CELL // 2] != GLASS_LEAD, "stained glass: lead width")
    print("ok  stained_glass.png 128x192, 6 panes, 4 px lead")

    # --- lamp pattern: bright centre and rings, dark between rings and outside
    px = check_png(os.path.join(TEXTURES, "lamp_pattern.png"), LAMP_SIZE, LAMP_SIZE)
    lum = lambda p: sum(p) / 3.0
    c = LAMP_SIZE // 2
    expect(lum(px[c][c]) > 200, "lamp: centre not bright")
    expect(lum(px[c][c + 6]) < 40, "lamp: trough at r=6 not dark")
    expect(lum(px[c][c + 12]) > 180, "lamp: crest at r=12 not bright")
    expect(px[0][0] == (0, 0, 0), "lamp: corner not black")
    expect(all(p[0] >= p[1] >= p[2] for row in px for p in row), "lamp: not warm-tinted")
    print("ok  lamp_pattern.png  128x128 concentric rings")

    # --- column.glb and column.obj: same closed, outward-wound geometry
    gpos, gtri, doc = decode_glb(read(os.path.join(MODELS, "column.glb")))
    opos, otri = decode_obj(read(os.path.join(MODELS, "column.obj")))
    expect(len(gtri) < 200, "column: too many triangles")
    expect(gtri == otri and len(gpos) == len(opos), "column: GLB and OBJ topology differ")
    expect(all(abs(a - b) < 1e-6 for p, q in zip(gpos, opos) for a, b in zip(p, q)),
           "column: GLB and OBJ positions differ")
    for pos, tri, label in ((gpos, gtri, "glb"), (opos, otri, "obj")):
        vol = signed_volume(pos, tri)
        expect(abs(vol - column_expected_volume()) < 1e-5,
               "column.%s: signed volume %.6f != %.6f" % (label, vol, column_expected_volume()))
        expect(edge_balance(tri) == 0, "column.%s: not closed / inconsistently wound" % label)
    acc = doc["accessors"][0]
    expect(acc["min"] == [-0.30000001192092896, 0.0, -0.30000001192092896]
           and abs(acc["max"][1] - 2.8) < 1e-6, "column: unexpected bounds %r %r"
           % (acc["min"], acc["max"]))
    print("ok  column.glb/.obj   %d vertices, %d triangles, volume %.4f m^3"
          % (len(gpos), len(gtri), signed_volume(gpos, gtri)))

    # --- shade.obj: on the sphere, open bottom, holes, outward winding
    pos, tri = decode_obj(read(os.path.join(MODELS, "shade.obj")))
    expect(all(abs(math.sqrt(dot(p, p)) - SHADE_RADIUS) < 1e-5 for p in pos), "shade: off sphere")
    expect(all(dot(tri_normal(pos, t), tri_centroid(pos, t)) > 0 for t in tri),
           "shade: a triangle faces inwards")
    expect(min(p[1] for p in pos) > -SHADE_RADIUS * 0.9, "shade: bottom not open")
    full = SHADE_SEGMENTS + 2 * SHADE_SEGMENTS * (SHADE_BANDS - SHADE_OPEN_BANDS - 1)
    expect(len(tri) < full and len(set(tri)) == len(tri), "shade: no holes / duplicate faces")
    used = {i for t in tri for i in t}
    expect(len(used) == len(pos), "shade: unused vertices")
    print("ok  shade.obj         %d vertices, %d triangles (closed-band total would be %d)"
          % (len(pos), len(tri), full))


def main(argv):
    if "--help" in argv or "-h" in argv:
        print(__doc__)
        return 0
    if "--check" not in argv:
        write_all()
    try:
        check_all()
    except (AssertionError, ValueError, OSError) as e:
        print("CHECK FAILED: %s" % e)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
