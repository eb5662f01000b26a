"""The library's own exception and warning classes.

Every error the library raises for bad input is a :class:`GlinterpError`
(a :class:`ValueError`, so ``except ValueError`` keeps working) whose message
names the offending argument and says what is wrong with it.
"""

__all__ = ["GlinterpError", "ProjectionWarning"]


class GlinterpError(ValueError):
    """Bad input: the message names the argument and what is wrong with it."""


class ProjectionWarning(UserWarning):
    """A projection onto SO(3) had no unique answer (a rank-deficient ambient
    matrix, e.g. the linear midpoint of two rotations 180 degrees apart).

    The result is still a valid rotation, never NaN; it is just one of several
    equally close ones.
    """
