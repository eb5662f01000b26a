"""``glinterp plot``: angular and linear speed (or acceleration) over t, one line per method.

For each method the curve through the scene's keys is sampled with the
analytic derivatives (``Interpolator.sample(n, order=1)`` / ``order=2``); the
magnitudes ``|omega(t)|`` and ``|dp/dt|`` (or ``|d omega/dt|`` and
``|d2p/dt2|``) are drawn over t, with each method's keys marked on its line,
and the legend gives each method's acceleration cost ``Interpolator.cost()``
(rotation + translation). Needs matplotlib, the ``plot`` extra.
"""

import importlib.util
import warnings

import numpy as np

import glinterp

from .output import write_encoded

__all__ = ["PLOT_INSTALL_COMMAND", "QUANTITIES", "PlotError", "plot_motion", "require_matplotlib"]

PLOT_INSTALL_COMMAND = "pip install 'glinterp[plot]'"

#: What ``--quantity`` can draw: the derivative orders of each.
QUANTITIES = {"speed": (1,), "acceleration": (2,), "both": (1, 2)}
# Below this many pixels the axes' labels do not fit (matplotlib then lays the figure out
# anyhow and warns); above, a figure of 4 bytes per pixel would take gigabytes.
MIN_WIDTH, MIN_HEIGHT_PER_ROW, MAX_SIDE = 300, 150, 8000

#: Samples per curve: fine enough for the peaks near a singular set to show.
SAMPLES = 2001

_TITLES = {1: ("angular speed |ω(t)|  (rad / unit t)", "linear speed |dp/dt|"),
           2: ("angular acceleration |dω/dt|", "linear acceleration |d²p/dt²|")}
_STYLES = {"natural": "-", "cardinal": "-", "bezier": "-", "geodesic": "--", "min_acceleration": "-"}


class PlotError(ValueError):
    """The plot cannot be drawn; ``str()`` is the one-line reason."""


def require_matplotlib():
    """Import matplotlib with the Agg backend, or raise PlotError naming the ``plot`` extra."""
    if importlib.util.find_spec("matplotlib") is None:
        raise PlotError(f"glinterp plot needs matplotlib, which is not installed: {PLOT_INSTALL_COMMAND}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _method_curve(interp, method):
    """``interp`` with ``method`` (W = I for min_acceleration, which has no other), or a reason."""
    changes = {"method": method}
    if method == "min_acceleration":
        changes["W"] = None
    try:
        curve = interp.copy(**changes)
        curve.domain          # builds: too few keys fail here
    except glinterp.GlinterpError as exc:
        return None, str(exc)
    return curve, None


def _cost_label(curve):
    try:
        cost = curve.cost()
    except glinterp.GlinterpError:
        return "acceleration cost diverges (singular set)"
    return (f"acceleration cost {_number(cost.total)} (rot {_number(cost.rotation)} + trans "
            f"{_number(cost.translation)})")


def _number(value):
    """4 significant digits; rounding-level values (a geodesic's, the optimum's) as 0."""
    return "0" if value < 1e-9 else f"{value:.4g}"


def plot_motion(interpolators, out, *, methods=glinterp.METHODS, quantity="speed", size=(1200, 800),
                title=None):
    """Draw the speed / acceleration magnitudes of every method to the PNG ``out``.

    Parameters
    ----------
    interpolators : sequence of glinterp.Interpolator
        The curves whose keys are plotted (the scene's objects and camera
        paths); each is re-built with every method of ``methods``.
    out : str or path
        The PNG to write.
    methods : sequence of str
        Names from :data:`glinterp.METHODS`.
    quantity : {"speed", "acceleration", "both"}
    size : (int, int)
        Width and height in pixels.
    title : str, optional

    Returns
    -------
    list of str
        One line per method that could not be built (too few keys), skipped.

    Raises
    ------
    PlotError
        matplotlib missing, an unknown quantity or method, a size too small
        for the panels' labels or above ``MAX_SIDE``, or no curve to draw.
    """
    plt = require_matplotlib()
    if quantity not in QUANTITIES:
        raise PlotError(f"--quantity must be one of {', '.join(QUANTITIES)}, got {quantity!r}")
    unknown = [m for m in methods if m not in glinterp.METHODS]
    if unknown or not methods:
        raise PlotError(f"--methods must be a comma-separated list of {', '.join(glinterp.METHODS)}, "
                        f"got {','.join(methods)!r}")
    orders = QUANTITIES[quantity]
    width, height = size
    least = (MIN_WIDTH, MIN_HEIGHT_PER_ROW * (len(orders) + 1))
    if width < least[0] or height < least[1] or max(width, height) > MAX_SIDE:
        raise PlotError(f"--size must be at least {least[0]}x{least[1]} for --quantity {quantity} (room for "
                        f"the axes' labels) and at most {MAX_SIDE} a side, got {width}x{height}")
    figure, axes = plt.subplots(len(orders), 2, figsize=(width / 100.0, height / 100.0), dpi=100,
                                squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    skipped, drawn = [], 0
    for number, interp in enumerate(interpolators):
        for index, method in enumerate(methods):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", glinterp.ProjectionWarning)   # the plot shows the peak
                curve, reason = _method_curve(interp, method)
                if curve is None:
                    skipped.append(f"{method}: {reason}")
                    continue
                t = np.linspace(*curve.domain, SAMPLES)
                keys = curve.times[(curve.times >= t[0]) & (curve.times <= t[-1])]
                label = method if len(interpolators) == 1 else f"{method} (curve {number + 1})"
                label = f"{label}: {_cost_label(curve)}"
                color = colors[(glinterp.METHODS.index(method) + 5 * number) % len(colors)]
                for row, order in enumerate(orders):
                    rates = curve.sample(SAMPLES, order=order)
                    at_keys = curve(keys, order=order)
                    for column, part in enumerate((slice(0, 3), slice(3, 6))):
                        ax = axes[row, column]
                        # Thinner for later methods, so coinciding lines (natural and
                        # min_acceleration translate alike) both stay visible.
                        ax.plot(t, np.linalg.norm(rates[:, part], axis=1), _STYLES[method], color=color,
                                lw=3.2 - 0.45 * index, label=label if (row, column) == (0, 0) else None)
                        ax.plot(keys, np.linalg.norm(at_keys[:, part], axis=1), "o", color=color, ms=5)
            drawn += 1
    if not drawn:
        raise PlotError("no method could be drawn: " + "; ".join(skipped))
    for row, order in enumerate(orders):
        for column in range(2):
            ax = axes[row, column]
            ax.set_title(_TITLES[order][column], fontsize=10)
            ax.set_xlabel("t")
            ax.set_ylim(bottom=0.0)
            ax.grid(True, alpha=0.3)
    axes[0, 0].plot([], [], "o", color="0.4", label="keys (dots)")
    figure.legend(loc="lower center", ncol=2 if len(methods) > 3 else 1, fontsize=8, frameon=False)
    if title:
        figure.suptitle(title, fontsize=11)
    rows = max(1, -(-(drawn + 1) // (2 if len(methods) > 3 else 1)))
    figure.tight_layout(rect=(0, min(0.45, 0.035 * rows * 800 / height + 0.02), 1, 0.96 if title else 1))
    try:
        write_encoded(out, lambda stream: figure.savefig(stream, format="png", dpi=100))
    finally:
        plt.close(figure)
    return skipped
