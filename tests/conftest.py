"""Shared fixtures and helpers.

GL fixtures skip with a reason on a machine without EGL or a display, but fail
instead when GLINTERP_REQUIRE_GL=1 (set by .ci/run), so CI can never pass with
the GL tests silently skipped. tests/run.sh sets GLINTERP_TEST_INSTALLED=1:
the session then refuses to start unless glinterp comes from the installed
package, not from the checkout.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

import glinterp

# .ci/run sets HYPOTHESIS_PROFILE=ci: the same examples in every CI run, so that a merge
# is judged on the code, not on the draw (elsewhere each run draws new ones).
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

REQUIRE_GL = os.environ.get("GLINTERP_REQUIRE_GL") == "1"
ROOT = Path(__file__).resolve().parents[1]
FAILED_DIR = Path(__file__).parent / "_failed"
# The folder holding the glinterp these tests import: the checkout, or site-packages.
PACKAGE_PARENT = Path(glinterp.__file__).resolve().parents[1]
VIEWER_EXTRA_MESSAGE = "pip install 'glinterp[viewer]'"
#: For tests of other properties on random or wide keys, whose curves may pass near the
#: projection's singular set: the ProjectionWarning is incidental there (pyproject.toml
#: makes every other warning an error; tests/test_interpolator.py and
#: tests/test_fast_projection.py test the warning itself).
may_pass_near_the_singular_set = pytest.mark.filterwarnings("ignore::glinterp.errors.ProjectionWarning")


def pytest_configure(config):
    if os.environ.get("GLINTERP_TEST_INSTALLED") == "1" and PACKAGE_PARENT == ROOT:
        raise pytest.UsageError(f"GLINTERP_TEST_INSTALLED=1 but glinterp is imported from the checkout "
                                f"({glinterp.__file__}), not the installed package: run pytest so that the "
                                "current folder is not on sys.path (.venv/bin/pytest)")


def pytest_report_header(config):
    return f"glinterp under test: {Path(glinterp.__file__).parent}"


def gl_unavailable(reason):
    """Skip (developer machine) or fail (CI) a test that needs GL it cannot get."""
    if REQUIRE_GL:
        pytest.fail(f"GLINTERP_REQUIRE_GL=1 but {reason}", pytrace=False)
    pytest.skip(reason)


def child_env(**changes):
    """The environment for a child Python that imports the same glinterp as these tests
    (the checkout during development, the installed package under tests/run.sh).
    ``NAME=None`` removes a variable."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(PACKAGE_PARENT), env.get("PYTHONPATH")) if p)
    for name, value in changes.items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = value
    return env


def run_checked(command, timeout=900, **kwargs):
    """Run ``command``; fail the test with its output unless it exits 0."""
    result = subprocess.run(command, capture_output=True, text=True, timeout=timeout, **kwargs)
    assert result.returncode == 0, f"{command} failed:\n{result.stdout[-3000:]}\n{result.stderr[-5000:]}"
    return result


def fresh_venv(path, *requirements):
    """A new virtual environment at ``path`` (no system site packages) with
    ``requirements`` pip-installed from the package registry; returns its bin folder."""
    import venv
    venv.EnvBuilder(with_pip=True, system_site_packages=False, clear=True).create(path)
    bin_dir = Path(path) / "bin"
    if requirements:
        run_checked([str(bin_dir / "python"), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                     *requirements])
    return bin_dir


def site_packages(bin_dir):
    """The site-packages folder of the venv whose bin folder is ``bin_dir``."""
    command = [str(bin_dir / "python"), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]
    return Path(run_checked(command).stdout.strip())


# -- pixels of the viewer's pictures ----------------------------------------------------

def red_mask(pixels):
    """The key cubes' red."""
    r, g, b = (pixels[..., i].astype(int) for i in range(3))
    return (r > 70) & (r > 2.5 * g) & (r > 2.5 * b)


def dark_mask(pixels):
    """Dark grey or black and not red: sample cubes, their edges, the path."""
    channels = pixels.astype(int)
    return (channels.max(axis=-1) < 110) & (np.ptp(channels, axis=-1) < 30)


def blue_mask(pixels):
    """The moving cube's blue."""
    channels = pixels.astype(int)
    return (channels[..., 2] > 150) & (channels[..., 2] > channels[..., 0] + 60)


# -- fixtures -------------------------------------------------------------------------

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


@pytest.fixture(scope="session")
def source_copy(tmp_path_factory):
    """The checkout's files (symbolic links kept) in a temporary folder, so that
    building a wheel or an editable install leaves no build/ or egg-info behind."""
    copy = tmp_path_factory.mktemp("source") / "glinterp"
    shutil.copytree(ROOT, copy, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache", ".hypothesis",
        "_failed", "out", ".ci-junit.xml", "node_modules"))
    return copy


@pytest.fixture(scope="session")
def wheel(source_copy, tmp_path_factory):
    """The glinterp wheel, built from the checkout with ``python -m build --wheel``."""
    out = tmp_path_factory.mktemp("wheels")
    run_checked([sys.executable, "-m", "build", "--wheel", "--outdir", str(out), str(source_copy)])
    (built,) = out.glob("glinterp-*.whl")
    return built


# ----------------------------------------------------------------------
# Evaluation backends (glinterp.backend): every test of the evaluation
# modules below runs once per available backend, numba included whenever it
# is installed (never skipped then: GLINTERP_REQUIRE_NUMBA=1, set by CI with
# the fast extra, makes a missing numba an error instead of a numpy-only run).
# test_pinned_results pins the numpy path's floats bit for bit, so it runs
# under numpy only; tests/test_backends.py compares the two backends.

def available_backends():
    """The backends this environment can run: numba (if installed) and numpy."""
    from glinterp.backends import numba_available
    if os.environ.get("GLINTERP_REQUIRE_NUMBA") == "1" and not numba_available():
        raise pytest.UsageError("GLINTERP_REQUIRE_NUMBA=1 but numba is not installed "
                                "(pip install 'glinterp[fast]')")
    return ["numba", "numpy"] if numba_available() else ["numpy"]


BACKEND_MODULES = {
    "test_sampling_matches_scipy", "test_fast_projection", "test_projection", "test_interpolator",
    "test_methods", "test_properties", "test_paper_example", "test_bad_input", "test_gl_dropin",
    "test_motion", "test_min_acceleration", "test_public_motion", "test_closed_loops", "test_single_key",
    "test_rate_kernels",
}
NUMPY_ONLY_MODULES = {"test_pinned_results"}


def pytest_generate_tests(metafunc):
    name = metafunc.module.__name__.rpartition(".")[2]
    if "evaluation_backend" not in metafunc.fixturenames:
        return
    if name in BACKEND_MODULES:
        metafunc.parametrize("evaluation_backend", available_backends(), indirect=True)
    elif name in NUMPY_ONLY_MODULES:
        metafunc.parametrize("evaluation_backend", ["numpy"], indirect=True)


@pytest.fixture(autouse=True)
def evaluation_backend(request):
    """The backend this test runs under (switched for the test, restored after);
    tests outside the evaluation modules run under the default backend."""
    from glinterp.backends import backend, use_backend
    name = getattr(request, "param", None)
    if name is None:
        yield backend()
        return
    use_backend(name)
    try:
        yield name
    finally:
        use_backend(None)
