"""The README's Python examples run as written (those needing a window or a live
OpenGL context are exercised by the viewer and drop-in tests instead)."""

import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
NEEDS_GL = ("show(", "glfw", "OpenGL", "moderngl", "glMultMatrixd")


@pytest.mark.parametrize("index", [i for i, b in enumerate(BLOCKS) if not any(w in b for w in NEEDS_GL)])
def test_readme_block_runs(index):
    namespace = {}
    exec(compile(BLOCKS[index], f"README.md block {index}", "exec"), namespace)
    arrays = [v for v in namespace.values() if isinstance(v, np.ndarray)]
    assert all(np.isfinite(a).all() for a in arrays)


def test_readme_has_examples():
    assert len(BLOCKS) >= 2
