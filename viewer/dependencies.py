"""The viewer's optional dependencies, the ``viewer`` extra of ``pyproject.toml``.

``import glinterp`` needs only numpy and scipy; the viewer also needs moderngl,
glfw, pyrr and Pillow. Every viewer module imports them through
:func:`require`, so a missing one is reported as one clear line that names
the extra, whichever entry point was used (``glinterp view``/``render``,
``python -m glinterp.viewer``, ``glinterp.show()`` or an import).
"""

import importlib
import importlib.util

__all__ = ["INSTALL_COMMAND", "MissingExtraError", "missing_viewer_packages", "require", "require_viewer_extra"]

INSTALL_COMMAND = "pip install 'glinterp[viewer]'"
# Import name -> the package to install, in the order the extra lists them.
VIEWER_MODULES = {"moderngl": "moderngl", "glfw": "glfw", "pyrr": "pyrr", "PIL": "Pillow"}


class MissingExtraError(ImportError):
    """The viewer's dependencies are not installed; the message is one line naming the extra."""


def missing_viewer_packages():
    """The packages of the ``viewer`` extra that cannot be imported, as pip names them."""
    return [VIEWER_MODULES[module] for module in _missing_modules()]


def _missing_modules():
    return [module for module in VIEWER_MODULES if importlib.util.find_spec(module) is None]


def require_viewer_extra():
    """Check that the whole ``viewer`` extra is installed.

    Raises
    ------
    MissingExtraError
        Naming every missing package and the command that installs them.
    """
    missing = _missing_modules()
    if missing:
        packages = ", ".join(VIEWER_MODULES[module] for module in missing)
        verb = "is" if len(missing) == 1 else "are"
        raise MissingExtraError(f"the glinterp viewer needs {packages}, which {verb} not installed: "
                                f"{INSTALL_COMMAND}", name=missing[0])


def require(module):
    """Import ``module`` (``"moderngl"``, ``"pyrr.matrix44"`` ...), a part of the ``viewer`` extra.

    Raises
    ------
    MissingExtraError
        If any package of the extra is missing.
    """
    if module.split(".")[0] not in VIEWER_MODULES:
        raise ValueError(f"{module!r} is not part of the viewer extra ({', '.join(VIEWER_MODULES)})")
    require_viewer_extra()
    return importlib.import_module(module)
