"""The library's own exception and warning classes.

Every error the library raises for bad input is a :class:`GlinterpError`
(a :class:`ValueError`, so ``except ValueError`` keeps working) whose message
names the offending argument and says what is wrong with it. A value of the
wrong *type* (a string for a number, a non-bool flag) is a :class:`TypeError`
instead, as in Python itself.
"""

__all__ = ["GlinterpError", "ProjectionWarning"]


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
