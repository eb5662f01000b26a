"""The glinterp viewer: red key cubes, dark interpolated cubes and the path,
in a live glfw window or rendered headless through EGL.

``show(*interpolators)`` opens the window from a script; ``glinterp view
[SCENE]``, ``glinterp render OUT.png`` and ``glinterp export
OUT.glb|OUT.gltf|OUT.json`` are the command line (:mod:`glinterp.viewer.cli`). Needs the ``viewer`` extra
(``pip install 'glinterp[viewer]'``): without it, each of these raises or
prints one line naming the extra (:mod:`glinterp.viewer.dependencies`).

Modules: :mod:`~glinterp.viewer.app` (the state and the frame code, shared by
the two backends :mod:`~glinterp.viewer.window` and
:mod:`~glinterp.viewer.headless`), :mod:`~glinterp.viewer.renderer` (the draw
calls), :mod:`~glinterp.viewer.targets` (framebuffers and readback),
:mod:`~glinterp.viewer.geometry` (what is drawn, and the settings),
:mod:`~glinterp.viewer.camera`, :mod:`~glinterp.viewer.scene` (SCENE files),
:mod:`~glinterp.viewer.export` (glTF and keyframe files of what is shown).
"""

__all__ = ["show"]


def show(*interpolators, samples=None, method=None, tension=None, size=(1024, 768), max_frames=None):
    """Open the viewer window on ``interpolators`` (the paper's example when none).

    Parameters
    ----------
    *interpolators : glinterp.Interpolator
        Objects to draw; those with ``is_view_path`` are camera paths (key ``C`` flies them).
    samples : int, optional
        Samples per curve (the scene's, else 11 as in the paper's figures).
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
    glinterp.viewer.dependencies.MissingExtraError
        An ImportError, if the ``viewer`` extra is not installed.
    TypeError
        If an argument has the wrong type.
    glinterp.GlinterpError
        If a setting has a bad value or the scene cannot be drawn.
    glinterp.viewer.window.WindowUnavailable
        If no window can be opened (no display): use ``glinterp render`` instead.

    Examples
    --------
    >>> import glinterp
    >>> glinterp.show(glinterp.paper_interpolator("cardinal"), samples=21)  # doctest: +SKIP
    """
    from .dependencies import require_viewer_extra
    require_viewer_extra()
    from .geometry import DEFAULT_SAMPLES, Settings
    from .scene import paper_scene, scene_from_interpolators
    from .window import Viewer
    width, height = _window_size(size)
    if max_frames is not None and (isinstance(max_frames, bool) or not isinstance(max_frames, int)):
        raise TypeError(f"max_frames must be an integer or None, got {type(max_frames).__name__} {max_frames!r}")
    scene = scene_from_interpolators(interpolators) if interpolators else paper_scene()
    settings = Settings(samples=(scene.samples or DEFAULT_SAMPLES) if samples is None else samples,
                        method=method, tension=tension)
    viewer = Viewer(scene, settings, size=(width, height))
    try:
        return viewer.run(max_frames=max_frames)
    finally:
        viewer.close()


def _window_size(size):
    import glinterp
    try:
        width, height = size
    except (TypeError, ValueError):
        raise TypeError(f"size must be (width, height), got {size!r}") from None
    for side in (width, height):
        if isinstance(side, bool) or not isinstance(side, int):
            raise TypeError(f"size must be two integers (width, height), got {size!r}")
    if width < 1 or height < 1:
        raise glinterp.GlinterpError(f"size must be positive (width, height), got {size!r}")
    return width, height
