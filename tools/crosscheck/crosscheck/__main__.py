"""`python -m crosscheck`: render an airlight scene in Mitsuba 3, and check airlight against it.

    render SCENE -o OUT.exr [--samples N]   Mitsuba's image (and its halves, OUT.a.exr, OUT.b.exr)
    check SCENE [--samples N] [--presets interactive,high] [--json F] [--limit X]
        Mitsuba against airlight's CPU reference and GPU presets (both metrics, and
        Mitsuba's own noise); exits 1 where the reference is further than X (energy-weighted)
        from Mitsuba.

Run from anywhere; `tools/crosscheck/run` sets up the environment first.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .scene import SceneError, load


class _Progress:
    """One line every ten seconds or so (and the last): samples done, rate, time left."""

    def __init__(self):
        self.last, self.k = -1e9, 0

    def __call__(self, k: int, n: int, elapsed: float) -> None:
        if k < self.k:  # the second half began
            self.last = -1e9
        self.k = k
        if k == n or elapsed - self.last >= 10.0:
            self.last = elapsed
            rate = k / elapsed if elapsed > 0 else 0.0
            left = (n - k) / rate if rate > 0 else 0.0
            print(f"  samples {k}/{n}, {rate:.0f}/s, {left:.0f} s left", file=sys.stderr, flush=True)


def write_exr(path: Path, image: np.ndarray) -> None:
    """Writes a linear RGB float32 OpenEXR atomically (a temporary file, then a rename)."""
    from .mitsuba_env import mi

    if not np.all(np.isfinite(image)):
        raise SystemExit(f"error: {path}: the image has non-finite pixels; nothing written")
    tmp = path.with_name(path.name + ".tmp.exr")
    mi.Bitmap(image.astype(np.float32), mi.Bitmap.PixelFormat.RGB).write(str(tmp))
    os.replace(tmp, path)


def read_exr(path: Path) -> np.ndarray:
    from .mitsuba_env import mi

    b = mi.Bitmap(str(path)).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False)
    return np.array(b, dtype=np.float64)


def _render(args) -> tuple[np.ndarray, np.ndarray, float]:
    from .single import render_halves

    scene = load(args.scene, args.width, args.height)
    c = scene.camera
    print(f"mitsuba: {args.scene} at {c.width}x{c.height}, {args.samples} samples a pixel in two halves", file=sys.stderr)
    start = time.monotonic()
    a, b = render_halves(scene, args.samples, args.seed, _Progress())
    return a, b, time.monotonic() - start


def cmd_render(args) -> int:
    a, b, seconds = _render(args)
    out = Path(args.output)
    write_exr(out.with_suffix(".a.exr"), a)
    write_exr(out.with_suffix(".b.exr"), b)
    write_exr(out, (a + b) / 2.0)
    print(f"wrote {out} ({seconds:.1f} s)", file=sys.stderr)
    return 0


def _airlight(binary: str, scene: str, out: Path, extra: list[str], w, h) -> float:
    cmd = [binary, "render", scene, "-o", str(out), *extra]
    if w:
        cmd += ["--width", str(w)]
    if h:
        cmd += ["--height", str(h)]
    start = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"error: {' '.join(cmd)} failed:\n{done.stderr.strip()}")
    return time.monotonic() - start


def cmd_check(args) -> int:
    from .metrics import compare

    binary = args.airlight or shutil.which("airlight")
    if binary is None:
        raise SystemExit("error: no airlight binary: pass --airlight target/release/airlight")
    a, b, seconds = _render(args)
    mitsuba = (a + b) / 2.0
    rows = {"noise (half A against the mean)": compare(a, mitsuba)}
    times = {"mitsuba": seconds}
    with tempfile.TemporaryDirectory() as tmp:
        runs = [("reference", ["--method", "reference"])]
        runs += [(p, ["--method", "dobashi2002", "--quality", p]) for p in args.presets if p]
        for name, extra in runs:
            out = Path(tmp) / f"{name}.exr"
            times[name] = _airlight(binary, args.scene, out, extra, args.width, args.height)
            rows[f"airlight {name}"] = compare(read_exr(out), mitsuba)
        if args.keep:
            for name, _ in runs:
                shutil.copy(Path(tmp) / f"{name}.exr", Path(args.keep) / f"{Path(args.scene).stem}-{name}.exr")
    if args.keep:
        write_exr(Path(args.keep) / f"{Path(args.scene).stem}-mitsuba.exr", mitsuba)
    print(f"\n{args.scene}: against Mitsuba 3 ({args.samples} samples a pixel), energy-weighted / per-pixel relative RMSE")
    for name, e in rows.items():
        print(f"  {name:34} {e.row()}   [{times.get(name.removeprefix('airlight '), seconds):.1f} s]")
    if args.json:
        record = {
            "scene": args.scene,
            "samples": args.samples,
            "size": list(mitsuba.shape[1::-1]),
            "seconds": times,
            "errors": {k: vars(v) for k, v in rows.items()},
        }
        tmp = Path(args.json + ".tmp")
        tmp.write_text(json.dumps(record, indent=1))
        os.replace(tmp, args.json)
    ref = rows["airlight reference"]
    if args.limit is not None and not ref.energy <= args.limit:
        print(f"error: the CPU reference is {ref.energy:.2e} from Mitsuba, energy-weighted, above --limit {args.limit}", file=sys.stderr)
        return 1
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="crosscheck", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    for name in ("render", "check"):
        s = sub.add_parser(name)
        s.add_argument("scene")
        s.add_argument("--samples", type=int, default=1024, help="samples a pixel (both halves together)")
        s.add_argument("--width", type=int, help="override the image width (pixels)")
        s.add_argument("--height", type=int, help="override the image height (pixels)")
        s.add_argument("--seed", type=int, default=1)
        if name == "render":
            s.add_argument("-o", "--output", required=True, help="the image (.exr); its halves are written beside it")
        else:
            s.add_argument("--airlight", help="the airlight binary (default: airlight on PATH)")
            s.add_argument("--presets", type=lambda v: v.split(","), default=["interactive", "high"])
            s.add_argument("--json", help="write the numbers here")
            s.add_argument("--keep", help="a folder to keep the images in")
            s.add_argument("--limit", type=float, help="fail where the reference is further than this from Mitsuba (energy-weighted)")
    args = p.parse_args(argv)
    try:
        return cmd_render(args) if args.command == "render" else cmd_check(args)
    except SceneError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
