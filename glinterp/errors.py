"""The library's own exception and warning classes.

Every error the library raises for bad input is a :class:`GlinterpError`
(a :class:`ValueError`, so ``except ValueError`` keeps working) whose message
names the offending argument and says what is wrong with it. A value of the
wrong *type* (a string for a number, a non-bool flag) is a :class:`TypeError`
instead, as in Python itself.
"""

import warnings
from typing import Callable

__all__ = ["GlinterpError", "SingularSetError", "CostConvergenceError", "ProjectionWarning",
           "first_singular"]


class GlinterpError(ValueError):
    """Bad input: the message names the argument and what is wrong with it.

    Examples
    --------
    >>> from glinterp import GlinterpError, rotation
    >>> try:
    ...     rotation(30, 0, 0, 0)
    ... except GlinterpError as error:
    ...     print(error)
    rotation axis (x, y, z) must be non-zero, got (0.0, 0.0, 0.0)
    >>> issubclass(GlinterpError, ValueError)
    True
    """


class SingularSetError(GlinterpError):
    """A derivative asked for where the projected curve has none: its ambient
    matrix lies on the projection's singular set (``sigma_2 + sign(det) sigma_3 =
    0`` to working precision), where the closest rotation is not unique.

    The Interpolator's message names the first such ``t`` in the order given (the
    same on both backends and for any ``workers``); ``interp.singular_intervals``
    lists where a curve comes near the set.

    Examples
    --------
    >>> import warnings
    >>> import numpy as np
    >>> import glinterp
    >>> interp = glinterp.Interpolator("natural", keys=[np.eye(4), glinterp.rotation(180, 1, 0, 0)])
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", glinterp.ProjectionWarning)  # the curve warns it passes there
    ...     try:
    ...         interp(np.array([0.1, 0.5]), order=1)
    ...     except glinterp.SingularSetError as error:
    ...         print(str(error).split(":")[0])
    the derivative at t = 0.5 does not exist
    """


class CostConvergenceError(GlinterpError):
    """A cost integral that does not converge: the motion's derivatives are
    unbounded near ``t`` (its attribute, in the integral's own time), e.g.
    where a projected curve passes through the projection's singular set.

    Examples
    --------
    >>> from glinterp import CostConvergenceError, GlinterpError
    >>> issubclass(CostConvergenceError, GlinterpError)
    True
    >>> CostConvergenceError("the cost integral does not converge", t=0.5).t
    0.5
    """

    def __init__(self, message: str, *, t: float):
        super().__init__(message)
        self.t = t


class ProjectionWarning(UserWarning):
    """A projection onto SO(3) had no unique answer (a rank-deficient ambient
    matrix, e.g. the linear midpoint of two rotations 180 degrees apart).

    The result is still a valid rotation, never NaN; it is just one of several
    equally close ones.

    Examples
    --------
    >>> import warnings
    >>> import numpy as np
    >>> from glinterp import ProjectionWarning, project_so3
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     R = project_so3(np.diag([1.0, 0.0, 0.0]))
    >>> [w.category.__name__ for w in caught]
    ['ProjectionWarning']
    >>> bool(np.allclose(R.T @ R, np.eye(3)))
    True
    """


def first_singular(count: int, attempt: Callable[[int, int], object]) -> int:
    """The index of the first of ``count`` items on the projection's singular set.

    ``attempt(lo, hi)`` computes items ``lo`` to ``hi - 1`` and raises
    :class:`SingularSetError` if and only if one of them lies on the set, as it
    does when each item (a sample, a quadrature piece) is computed on its own. The
    whole range is taken to have raised already; halving it finds the first such
    item in about ``log2(count)`` attempts, of total work about twice one
    attempt on the whole range. :class:`ProjectionWarning` is silenced meanwhile:
    the whole attempt has warned.

    Parameters
    ----------
    count : int
        Number of items, at least 1.
    attempt : callable
        ``attempt(lo, hi)``; its return value is ignored.

    Returns
    -------
    int
        The first index ``i`` such that ``attempt(i, i + 1)`` raises.

    Examples
    --------
    >>> from glinterp.errors import SingularSetError, first_singular
    >>> singular = [False, False, True, False, True]
    >>> def attempt(lo, hi):
    ...     if any(singular[lo:hi]):
    ...         raise SingularSetError("on the set")
    >>> first_singular(len(singular), attempt)
    2
    """
    lo, hi = 0, count
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            try:
                attempt(lo, mid)
            except SingularSetError:
                hi = mid
            else:
                lo = mid
    return lo
