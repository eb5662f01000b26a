"""``glinterp``: the command line.

``glinterp view [SCENE]`` opens the live viewer (the default subcommand);
``glinterp render OUT.png`` renders the same picture headless through EGL.
Exit status: 0 success, 2 bad arguments, a bad scene, or no display / EGL.
"""

import argparse
import math
import sys
from pathlib import Path

import glinterp

from .geometry import Settings
from .scene import PAPER_SAMPLES, SceneError, SceneWatcher, load_scene, paper_scene

__all__ = ["main", "build_parser"]

DEFAULT_SIZE = (1024, 768)
MAX_SIDE = 16384
MAX_SAMPLES = 1_000_000


def parse_size(text):
    """``"WxH"`` -> (W, H), both 1 .. 16384 (argparse type)."""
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


def _add_settings(parser):
    parser.add_argument("--method", choices=glinterp.METHODS,
                        help="interpolation method for every curve (default: each scene's own; natural for the paper)")
    parser.add_argument("--samples", type=parse_samples,
                        help=f"samples per curve (default: the scene's `samples`, else {PAPER_SAMPLES} as in the paper)")
    parser.add_argument("--tension", type=parse_tension, help="cardinal-spline tension c (0: Catmull-Rom)")
    parser.add_argument("--size", type=parse_size, default=DEFAULT_SIZE, metavar="WxH",
                        help="picture / window size in pixels (default 1024x768)")


def build_parser():
    """The argument parser of ``glinterp`` (subcommands ``view`` and ``render``)."""
    parser = argparse.ArgumentParser(
        prog="glinterp",
        description="View or render SE(3) keyframe interpolation: red key cubes, dark interpolated "
                    "cubes and the path, as in Garpestad (2009).")
    commands = parser.add_subparsers(dest="command", metavar="{view,render}")
    view = commands.add_parser("view", help="open the live viewer window (default)",
                               description="Open the live viewer. SCENE is a Python file building "
                                           "glinterp.Interpolator objects; it is re-run when saved. "
                                           "Without SCENE: the paper's example. Press H in the window for keys.")
    view.add_argument("scene", nargs="?", metavar="SCENE", help="scene file (.py)")
    _add_settings(view)
    render = commands.add_parser("render", help="render a PNG headless through EGL (no display needed)",
                                 description="Render the viewer's picture headless through EGL.")
    render.add_argument("out", metavar="OUT.png", help="output PNG (a .gif with --gif)")
    render.add_argument("--scene", metavar="FILE", help="scene file (.py); default: the paper's example")
    _add_settings(render)
    render.set_defaults(subparser=render)
    render.add_argument("--gif", action="store_true",
                        help="write an animated GIF of a cube moving along each curve instead (OUT must end in .gif)")
    return parser


def main(argv=None):
    """Run ``glinterp``; returns the exit status."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in ("view", "render", "-h", "--help"):
        argv = ["view", *argv]     # `glinterp [SCENE] [options]` means `glinterp view ...`
    args = parser.parse_args(argv)
    if args.command == "render":
        _check_output(args.subparser, args)
    try:
        return _view(args) if args.command == "view" else _render(args)
    except SceneError as exc:
        return _fail(str(exc))
    except glinterp.GlinterpError as exc:   # e.g. a scene whose curves cannot be built
        return _fail(f"cannot draw the scene: {exc}")
    except KeyboardInterrupt:
        return 130


def _fail(message):
    print(f"glinterp: error: {message}", file=sys.stderr)
    return 2


def _check_output(parser, args):
    out = Path(args.out)
    wanted = ".gif" if args.gif else ".png"
    if out.suffix.lower() != wanted:
        parser.error(f"OUT.png must end in {wanted}{' with --gif' if args.gif else ''}, got {args.out!r}")
    if not out.parent.is_dir():
        parser.error(f"the folder of OUT ({out.parent}) does not exist")


def _settings(args, scene):
    return Settings(samples=args.samples or scene.samples or PAPER_SAMPLES, method=args.method,
                    tension=args.tension)


def _view(args):
    from .geometry import build_geometry
    from .window import Viewer, WindowUnavailable
    watcher = SceneWatcher(args.scene) if args.scene else None
    scene = watcher.scene if watcher else paper_scene()
    settings = _settings(args, scene)
    build_geometry(scene, settings)   # a scene that cannot be drawn fails here, before any window
    try:
        viewer = Viewer(scene, settings, size=args.size, watcher=watcher)
    except WindowUnavailable as exc:
        return _fail(f"cannot open a window: {exc}. Without a display, render headless with "
                     "`glinterp render OUT.png`")
    try:
        print("glinterp: press H in the window for the keys", file=sys.stderr)
        return viewer.run()
    finally:
        viewer.close()


def _render(args):
    from PIL import Image
    from .headless import HeadlessUnavailable, create_context, render_gif, render_scene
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
            Image.fromarray(pixels).save(args.out)
    finally:
        ctx.release()
    print(f"glinterp: wrote {args.out}", file=sys.stderr)
    return 0
