"""Shared fixtures. GL fixtures skip with a reason on a machine without EGL or a
display, but fail instead when GLINTERP_REQUIRE_GL=1 (set by .ci/run), so CI can
never pass with the GL tests silently skipped."""

import os
from pathlib import Path

import pytest

REQUIRE_GL = os.environ.get("GLINTERP_REQUIRE_GL") == "1"
FAILED_DIR = Path(__file__).parent / "_failed"


def gl_unavailable(reason):
    """Skip (developer machine) or fail (CI) a test that needs GL it cannot get."""
    if REQUIRE_GL:
        pytest.fail(f"GLINTERP_REQUIRE_GL=1 but {reason}", pytrace=False)
    pytest.skip(reason)


@pytest.fixture(scope="session")
def egl_ctx():
    """One headless moderngl context through EGL (Mesa llvmpipe here), shared by
    every screenshot test, as in moderngl's own tests/conftest.py."""
    try:
        import moderngl
        ctx = moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as exc:  # no libEGL, no Mesa driver, ...
        gl_unavailable(f"no EGL OpenGL 3.3 context ({exc}); install libegl1 and libgl1-mesa-dri")
    yield ctx
    ctx.release()


@pytest.fixture
def failed_image_dir():
    """Where a screenshot test saves the image it rejected, for inspection."""
    FAILED_DIR.mkdir(exist_ok=True)
    return FAILED_DIR
