"""The glinterp viewer: red key cubes, dark interpolated cubes and the path,
in a live glfw window or rendered headless through EGL.

``show(*interpolators)`` opens the window from a script; ``glinterp view
[SCENE]`` and ``glinterp render OUT.png`` are the command line (:mod:`viewer.cli`).
"""

__all__ = ["show"]


def show(*interpolators, samples=None, method=None, tension=None, size=(1024, 768), max_frames=None):
    """Open the viewer window on ``interpolators`` (the paper's example when none).

    Parameters
    ----------
    *interpolators : glinterp.Interpolator
        Objects to draw; those with ``is_view_path`` are camera paths (key ``C`` flies them).
    samples : int, optional
        Samples per curve (11, the paper's figures, by default).
    method, tension : optional
        Override every interpolator's method / cardinal tension.
    size : (width, height)
        The window size in screen coordinates.
    max_frames : int, optional
        Close after this many frames (for scripts and tests).

    Returns
    -------
    int
        0 when the window was closed.

    Raises
    ------
    viewer.window.WindowUnavailable
        If no window can be opened (no display): use ``glinterp render`` instead.
    """
    from .geometry import Settings
    from .scene import paper_scene, scene_from_interpolators
    from .window import Viewer
    scene = scene_from_interpolators(interpolators) if interpolators else paper_scene()
    settings = Settings(samples=samples or scene.samples or 11, method=method, tension=tension)
    viewer = Viewer(scene, settings, size=size)
    try:
        return viewer.run(max_frames=max_frames)
    finally:
        viewer.close()
