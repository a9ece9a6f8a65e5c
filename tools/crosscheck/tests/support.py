"""What the cross-check's tests share: the package on the path, the repository's root, a scene
parsed from text, and Henyey-Greenstein written out (scene-format.md)."""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
REPO = HERE.parents[2]

from crosscheck import scene  # noqa: E402


def parse(text: str, name: str = "test.toml") -> scene.Scene:
    """The scene of `text`, read from a file called `name` in a temporary folder."""
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / name
        p.write_text(text)
        return scene.load(p)


def hg(g: float, cos: float) -> float:
    """(1 - g²) / (4π (1 + g² - 2 g cos)^{3/2}), cos between the light's travel and the eye."""
    return (1 - g * g) / (4 * math.pi * (1 + g * g - 2 * g * cos) ** 1.5)
