"""Which evaluation backend runs: compiled numba kernels or the numpy path.

With the optional ``fast`` extra (``pip install 'glinterp[fast]'``, which adds
numba) every evaluation path (sampling, ``__call__``, ``getGLInterpolation``,
the projection functions) runs the compiled kernels of
:mod:`glinterp.kernels`; without it, or with ``GLINTERP_BACKEND=numpy``, the
numpy path runs. Both give the same results to ~1e-12 (one set of tests
holds them together).

The choice is made once, on the first evaluation, from the environment
variable ``GLINTERP_BACKEND``:

- unset or empty: ``"numba"`` if numba imports, else ``"numpy"``;
- ``numpy``: the numpy path;
- ``numba``: the kernels; a :class:`~glinterp.GlinterpError` naming the
  variable and the extra if numba does not import.

Any other value is a :class:`~glinterp.GlinterpError` naming the variable.
``import glinterp`` never imports numba: the probe runs on first use.
"""

import importlib.util
import os
import sys

from .errors import GlinterpError

__all__ = ["backend", "BACKENDS", "use_backend", "numba_available"]

#: The backends, in order of preference.
BACKENDS = ("numba", "numpy")

VARIABLE = "GLINTERP_BACKEND"
EXTRA = "pip install 'glinterp[fast]'"

_chosen = None


def backend() -> str:
    """The active evaluation backend: ``"numba"`` or ``"numpy"``.

    Returns
    -------
    str
        ``"numba"`` when the compiled kernels run, ``"numpy"`` otherwise.

    Raises
    ------
    GlinterpError
        ``GLINTERP_BACKEND`` is neither ``numpy`` nor ``numba``, or is
        ``numba`` without numba installed (the message names the extra).

    Examples
    --------
    >>> import glinterp
    >>> glinterp.backend() in ("numba", "numpy")
    True
    """
    global _chosen
    if _chosen is None:
        _chosen = _from_environment(os.environ.get(VARIABLE, ""))
    return _chosen


def use_backend(name: str | None) -> str:
    """Switch the backend for this process (tests, benchmarks); ``None`` re-reads the environment.

    Parameters
    ----------
    name : {"numba", "numpy"} or None

    Returns
    -------
    str
        The backend now active.

    Raises
    ------
    TypeError
        ``name`` not a string or None.
    GlinterpError
        An unknown name, or ``"numba"`` without numba installed.

    Examples
    --------
    >>> from glinterp.backends import use_backend
    >>> use_backend("numpy")
    'numpy'
    >>> use_backend(None) in ("numba", "numpy")
    True
    """
    global _chosen
    if name is not None and not isinstance(name, str):
        raise TypeError(f"backend name must be a string or None, got {type(name).__name__}")
    _chosen = _from_environment(os.environ.get(VARIABLE, "") if name is None else name,
                                source="backend name" if name is not None else VARIABLE)
    return _chosen


def numba_available() -> bool:
    """Whether numba is installed (found without importing it).

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        Never in practice (importlib's error for a broken ``numba`` module spec).

    Examples
    --------
    >>> isinstance(numba_available(), bool)
    True
    """
    if "numba" in sys.modules:          # None there means "blocked" (import fails)
        return sys.modules["numba"] is not None
    return importlib.util.find_spec("numba") is not None


def _from_environment(value, source=VARIABLE):
    value = value.strip().lower()
    if value == "":
        return "numba" if numba_available() else "numpy"
    if value not in BACKENDS:
        raise GlinterpError(f"{source}={value!r} is not a backend: use {VARIABLE}=numpy or "
                            f"{VARIABLE}=numba (the latter needs {EXTRA})")
    if value == "numba" and not numba_available():
        raise GlinterpError(f"{source}=numba but numba is not installed: {EXTRA}, or set "
                            f"{VARIABLE}=numpy")
    return value
