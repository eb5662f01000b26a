"""``glinterp``: the command line.

``glinterp view [SCENE]`` opens the live viewer (the default subcommand);
``glinterp render OUT.png`` renders the same picture headless through EGL;
``glinterp export OUT.glb|OUT.gltf|OUT.json`` writes the motion as a glTF
scene or as keyframe files (:mod:`glinterp.viewer.export`); ``glinterp plot
OUT.png`` draws each method's speed or acceleration over t with matplotlib
(the ``plot`` extra; it needs no OpenGL). A SCENE is a ``.py`` script or a
``.json`` keyframe file.
Exit status: 0 success, 2 bad arguments, a bad scene or output, a missing
``viewer`` extra, or no display / EGL; every error is one line on stderr.
"""

import argparse
import errno
import math
import os
import sys
from pathlib import Path

import glinterp

from .dependencies import MissingExtraError, require, require_viewer_extra
from .export import EXPORT_SUFFIXES, GLTF_SUFFIXES, export_geometry
from .geometry import DEFAULT_SAMPLES, MAX_SAMPLES, Settings
from .output import write_encoded
from .scene import SceneError, SceneWatcher, load_scene, paper_scene

__all__ = ["main", "build_parser"]

DEFAULT_SIZE = (1024, 768)
# X11 window coordinates are signed 16-bit: a larger window aborts the process
# (BadValue) at its first frame. The GL implementation's own, usually smaller,
# limit is checked once its context exists.
MAX_SIDE = 32767


class OutputError(ValueError):
    """OUT cannot be written; the message says why."""


class _Parser(argparse.ArgumentParser):
    """argparse, with errors as one line (the usage is one ``--help`` away)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def parse_size(text):
    """``"WxH"`` -> (W, H), both 1 .. 32767 (argparse type); the GL's own limit is checked later."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise argparse.ArgumentTypeError(f"must be WIDTHxHEIGHT in pixels, e.g. 1024x768, got {text!r}")
    width, height = (int(p) for p in parts)
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise argparse.ArgumentTypeError(f"width and height must be 1 .. {MAX_SIDE} pixels, got {text!r}")
    return width, height


def parse_samples(text):
    """A sample count, 2 .. 1,000,000 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if not 2 <= value <= MAX_SAMPLES:
        raise argparse.ArgumentTypeError(f"must be 2 .. {MAX_SAMPLES:,}, got {value}")
    return value


def parse_tension(text):
    """A finite cardinal tension (argparse type)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def parse_positive(text):
    """A positive, finite number (argparse type, for --fps and --duration)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be positive and finite, got {text!r}")
    return value


def _add_method(parser):
    parser.add_argument("--method", choices=glinterp.METHODS,
                        help="interpolation method for every curve (default: each scene's own; natural for the paper)")
    parser.add_argument("--tension", type=parse_tension, help="cardinal-spline tension c (0: Catmull-Rom)")


def _add_settings(parser):
    _add_method(parser)
    parser.add_argument("--samples", type=parse_samples,
                        help=f"samples per curve (default: the scene's `samples`, else {DEFAULT_SAMPLES} as in the paper)")
    parser.add_argument("--size", type=parse_size, default=DEFAULT_SIZE, metavar="WxH",
                        help="picture / window size in pixels (default 1024x768)")


def build_parser():
    """The argument parser of ``glinterp`` (subcommands ``view``, ``render`` and ``export``)."""
    parser = _Parser(
        prog="glinterp",
        description="View or render SE(3) keyframe interpolation: red key cubes, dark interpolated "
                    "cubes and the path, as in Garpestad (2009).")
    commands = parser.add_subparsers(dest="command", metavar="{view,render,export,plot}", parser_class=_Parser)
    view = commands.add_parser("view", help="open the live viewer window (default)",
                               description="Open the live viewer. SCENE is a Python file building "
                                           "glinterp.Interpolator objects, or a glinterp keyframe file (.json); "
                                           "it is loaded again when saved. "
                                           "Without SCENE: the paper's example. Press H in the window for keys.")
    view.add_argument("scene", nargs="?", metavar="SCENE", help="scene file (.py or keyframe .json)")
    _add_settings(view)
    render = commands.add_parser("render", help="render a PNG headless through EGL (no display needed)",
                                 description="Render the viewer's picture headless through EGL.")
    render.add_argument("out", metavar="OUT.png", help="output PNG (a .gif with --gif)")
    render.add_argument("--scene", metavar="FILE",
                        help="scene file (.py or keyframe .json); default: the paper's example")
    _add_settings(render)
    render.add_argument("--gif", action="store_true",
                        help="write an animated GIF of a cube moving along each curve instead (OUT must end in .gif)")
    export = commands.add_parser(
        "export", help="write the motion as a glTF scene (.glb, .gltf) or keyframe files (.json)",
        description="Write the scene's motion as an animated glTF 2.0 scene (.glb binary, .gltf with the "
                    "buffer embedded; cubes of the viewer's size, baked LINEAR samples) or as glinterp "
                    "keyframe files (.json: OUT.json for one curve, OUT-0.json, OUT-1.json ... for several, "
                    "objects first, then camera paths).")
    export.add_argument("out", metavar="OUT", help="output file: .glb, .gltf or .json")
    export.add_argument("--scene", metavar="FILE",
                        help="scene file (.py or keyframe .json); default: the paper's example")
    _add_method(export)
    export.add_argument("--fps", type=parse_positive,
                        help="glTF: samples per second of the baked animation (default 60)")
    export.add_argument("--duration", type=parse_positive,
                        help="glTF: seconds each curve plays (default: 1 s per key segment)")
    _add_plot(commands)
    return parser


def parse_methods(text):
    """``"natural,cardinal"`` -> a tuple of method names (argparse type)."""
    methods = tuple(m.strip() for m in text.split(",") if m.strip())
    unknown = [m for m in methods if m not in glinterp.METHODS]
    if unknown or not methods:
        raise argparse.ArgumentTypeError(f"must be a comma-separated list of {', '.join(glinterp.METHODS)}, "
                                         f"got {text!r}")
    return methods


def _add_plot(commands):
    plot = commands.add_parser("plot", help="plot each method's angular and linear speed over t (matplotlib)",
                               description="Plot |omega(t)| and |dp/dt| (or the accelerations) over t for "
                                           "each method through the scene's keys, keys marked, each "
                                           "method's acceleration cost in the legend. Needs the plot extra.")
    plot.add_argument("out", metavar="OUT.png", help="output PNG")
    plot.add_argument("--scene", metavar="FILE", help="scene file (.py); default: the paper's example")
    plot.add_argument("--methods", type=parse_methods, default=glinterp.METHODS, metavar="M1,M2,...",
                      help=f"methods to plot (default: all, {','.join(glinterp.METHODS)})")
    plot.add_argument("--quantity", choices=("speed", "acceleration", "both"), default="speed",
                      help="speed: |omega| and |dp/dt|; acceleration: |d omega/dt| and |d2p/dt2|; both")
    plot.add_argument("--size", type=parse_size, default=(1200, 800), metavar="WxH",
                      help="picture size in pixels (default 1200x800)")


def main(argv=None):
    """Run ``glinterp``; returns the exit status."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in ("view", "render", "export", "plot", "-h", "--help"):
        argv = ["view", *argv]     # `glinterp [SCENE] [options]` means `glinterp view ...`
    args = parser.parse_args(argv)
    if args.command == "plot":
        return _plot(args)
    try:
        if args.command == "export":   # no GL: needs neither the viewer extra nor a display
            return _export(args)
        require_viewer_extra()
        if args.command == "render":
            _check_output(args.out, ".gif" if args.gif else ".png")
        return _view(args) if args.command == "view" else _render(args)
    except (MissingExtraError, SceneError, OutputError) as exc:
        return _fail(str(exc))
    except glinterp.GlinterpError as exc:   # a bad setting, as Settings reports it
        return _fail(f"cannot draw the scene: {exc}")
    except KeyboardInterrupt:
        return 130


def _export(args):
    suffix = Path(args.out).suffix.lower()
    if suffix not in EXPORT_SUFFIXES:
        raise OutputError(f"OUT must end in {', '.join(EXPORT_SUFFIXES)}, got {args.out!r}")
    if suffix not in GLTF_SUFFIXES and (args.fps is not None or args.duration is not None):
        raise OutputError(f"--fps and --duration are for glTF (.glb, .gltf); a keyframe file "
                          f"({args.out}) keeps the keys, not samples")
    from .app import scene_geometry
    scene = load_scene(args.scene) if args.scene else paper_scene()
    geometry = scene_geometry(scene, Settings(method=args.method, tension=args.tension))
    for note in geometry.notes:
        print(f"glinterp: {note}", file=sys.stderr)
    options = {} if args.fps is None else {"fps": args.fps}
    try:
        paths = export_geometry(args.out, geometry, duration=args.duration, **options)
    except ImportError as exc:
        return _fail(str(exc))
    except glinterp.GlinterpError as exc:
        return _fail(f"cannot export: {exc}")
    print(f"glinterp: wrote {', '.join(map(str, paths))}", file=sys.stderr)
    return 0


def _fail(message):
    print(f"glinterp: error: {message}", file=sys.stderr)
    return 2


def _check_output(out, suffix):
    """Fail before rendering on an OUT that cannot be written, leaving any existing file as it is."""
    path = Path(out)
    if path.is_dir() or out.endswith(("/", os.sep)):
        raise OutputError(f"OUT {out} is a folder: give a file name, e.g. {path / ('out' + suffix)}")
    if path.suffix.lower() != suffix:
        with_gif = " with --gif" if suffix == ".gif" else ""
        raise OutputError(f"OUT must end in {suffix}{with_gif}, got {out!r}")
    folder = path.parent
    if not folder.exists():
        raise OutputError(f"the folder of OUT ({folder}) does not exist")
    if not folder.is_dir():
        raise OutputError(f"the folder of OUT ({folder}) is not a folder")
    existed = path.exists()
    try:   # what saving will do, without truncating a file that is there
        descriptor = os.open(path, os.O_WRONLY | (0 if existed else os.O_CREAT | os.O_EXCL), 0o666)
    except OSError as exc:
        raise OutputError(_write_error(path, exc)) from None
    os.close(descriptor)
    if not existed:
        path.unlink()


def _write_error(path, exc):
    reason = exc.strerror or str(exc)
    if exc.errno == errno.ENOENT:   # the folder is there but refuses new files (/proc, ...)
        return f"cannot write OUT {path}: its folder {path.parent} does not take new files ({reason})"
    return f"cannot write OUT {path}: {reason}"


def _settings(args, scene):
    return Settings(samples=args.samples or scene.samples or DEFAULT_SAMPLES, method=args.method,
                    tension=args.tension)


def _view(args):
    from .app import scene_geometry
    from .targets import FramebufferSizeError
    from .window import Viewer, WindowUnavailable
    watcher = SceneWatcher(args.scene) if args.scene else None
    scene = watcher.scene if watcher else paper_scene()
    settings = _settings(args, scene)
    scene_geometry(scene, settings)   # a scene that cannot be drawn fails here, before any window
    try:
        viewer = Viewer(scene, settings, size=args.size, watcher=watcher)
    except WindowUnavailable as exc:
        return _fail(f"cannot open a window: {exc}. Without a display, render headless with "
                     "`glinterp render OUT.png`")
    except FramebufferSizeError as exc:
        return _fail(f"--size: {exc}")
    try:
        print("glinterp: press H in the window for the keys", file=sys.stderr)
        return viewer.run()
    finally:
        viewer.close()


def _render(args):
    from .headless import HeadlessUnavailable, create_context, render_gif, render_scene
    from .targets import FramebufferSizeError
    image = require("PIL.Image")
    scene = load_scene(args.scene) if args.scene else paper_scene()
    settings = _settings(args, scene)
    try:
        ctx = create_context()
    except HeadlessUnavailable as exc:
        return _fail(str(exc))
    try:
        if args.gif:
            render_gif(ctx, scene, args.out, settings, size=args.size)
        else:
            pixels, _ = render_scene(ctx, scene, settings, size=args.size)
            write_encoded(args.out, lambda stream: image.fromarray(pixels).save(stream, format="PNG"))
    except FramebufferSizeError as exc:
        return _fail(f"--size: {exc}")
    except OSError as exc:   # the disk filled up, the folder went away ... while saving
        return _fail(_write_error(Path(args.out), exc))
    finally:
        ctx.release()
    print(f"glinterp: wrote {args.out}", file=sys.stderr)
    return 0


def _plot(args):
    """``glinterp plot``: matplotlib only, no OpenGL (see :mod:`glinterp.viewer.plot`)."""
    from .plot import PlotError, plot_motion, require_matplotlib
    try:
        require_matplotlib()
        _check_output(args.out, ".png")
        scene = load_scene(args.scene) if args.scene else paper_scene()
        title = f"scene {args.scene}" if args.scene else "the paper's example (Garpestad 2009)"
        skipped = plot_motion(scene.objects + scene.camera_paths, args.out, methods=args.methods,
                              quantity=args.quantity, size=args.size, title=title)
    except (PlotError, SceneError, OutputError) as exc:
        return _fail(str(exc))
    except glinterp.GlinterpError as exc:
        return _fail(f"cannot plot the scene: {exc}")
    except OSError as exc:
        return _fail(_write_error(Path(args.out), exc))
    for line in skipped:
        print(f"glinterp: skipped {line}", file=sys.stderr)
    print(f"glinterp: wrote {args.out}", file=sys.stderr)
    return 0
