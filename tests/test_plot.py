"""``glinterp plot``: the PNG is written at the asked size with non-blank axes, bad
arguments and a missing matplotlib are one-line errors with exit status 2."""

import importlib.util
import re
import warnings

import numpy as np
import pytest
from PIL import Image

import glinterp
from glinterp.viewer import cli, plot


def axes_boxes(path):
    """Pixels of the image and the fraction of non-white pixels in each quadrant."""
    pixels = np.asarray(Image.open(path).convert("L"))
    h, w = pixels.shape
    quadrants = [pixels[:h // 2, :w // 2], pixels[:h // 2, w // 2:], pixels[h // 2:, :w // 2],
                 pixels[h // 2:, w // 2:]]
    return pixels, [float(np.mean(q < 200)) for q in quadrants]


@pytest.mark.parametrize("quantity,size", [("speed", (640, 480)), ("both", (900, 700))])
def test_plot_writes_a_png_of_the_asked_size_with_curves_in_every_axes(tmp_path, capsys, quantity, size):
    out = tmp_path / "motion.png"
    status = cli.main(["plot", str(out), "--quantity", quantity, "--size", f"{size[0]}x{size[1]}"])
    assert status == 0, capsys.readouterr().err
    with Image.open(out) as image:
        assert image.size == size
    pixels, ink = axes_boxes(out)
    rows = [0, 1] if quantity == "speed" else [0, 1, 2, 3]
    assert all(ink[q] > 0.01 for q in rows), ink              # lines, ticks, labels in every axes
    # Colour: the method lines are drawn (not only black axes).
    rgb = np.asarray(Image.open(out).convert("RGB")).astype(int)
    saturated = np.abs(rgb[..., 0] - rgb[..., 2]) > 80
    assert saturated.mean() > 0.002
    assert "wrote" in capsys.readouterr().err


@pytest.mark.parametrize("quantity, size, match", [
    ("speed", "10x10", r"--size must be at least 300x300 for --quantity speed \(room for the axes' labels\) and "
                       r"at most 8000 a side, got 10x10"),
    ("both", "400x300", r"--size must be at least 300x450 for --quantity both"),
    ("speed", "9000x600", r"at most 8000 a side, got 9000x600"),
])
def test_plot_sizes_it_cannot_lay_out_are_one_clear_error(tmp_path, capsys, quantity, size, match):
    out = tmp_path / "motion.png"
    assert cli.main(["plot", str(out), "--quantity", quantity, "--size", size]) == 2
    assert re.search(match, capsys.readouterr().err)
    assert not out.exists()


@pytest.mark.parametrize("quantity, size", [("speed", (300, 300)), ("both", (300, 450))])
def test_plot_at_its_smallest_sizes_lays_out_without_a_warning(tmp_path, quantity, size):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plot.plot_motion([glinterp.paper_interpolator()], tmp_path / "small.png", quantity=quantity, size=size)


def test_plot_legend_costs_are_the_interpolators_costs(tmp_path, monkeypatch):
    labels = []
    original = plot._cost_label
    monkeypatch.setattr(plot, "_cost_label", lambda curve: labels.append((curve.method, curve.cost().total))
                        or original(curve))
    plot.plot_motion([glinterp.paper_interpolator()], tmp_path / "a.png", methods=("natural", "min_acceleration"),
                     size=(400, 300))
    assert [m for m, _ in labels] == ["natural", "min_acceleration"]
    assert labels[0][1] == pytest.approx(glinterp.paper_interpolator().cost().total)
    assert plot._number(labels[1][1] - 1123.2) != "" and plot._number(1e-12) == "0"


def test_plot_of_a_scene_with_methods_it_cannot_build_skips_them(tmp_path, capsys):
    scene = tmp_path / "three.py"
    scene.write_text("import glinterp\ninterp = glinterp.Interpolator()\n"
                     "for angle in (0, 90, 200):\n    interp.ILoadIdentity()\n"
                     "    interp.IglRotated(angle, 0, 1, 0)\n    interp.IPushMatrix()\n")
    out = tmp_path / "three.png"
    assert cli.main(["plot", str(out), "--scene", str(scene), "--methods", "natural,cardinal"]) == 0
    err = capsys.readouterr().err
    assert "skipped cardinal" in err and "needs at least 4 keys" in err
    with Image.open(out) as image:
        assert image.size == (1200, 800)


@pytest.mark.parametrize("argv,match", [
    (["--methods", "natural,spline"], "--methods: must be a comma-separated list of natural"),
    (["--quantity", "jerk"], "--quantity: invalid choice"),
    (["--size", "12"], "--size: must be WIDTHxHEIGHT"),
])
def test_plot_bad_arguments_are_one_line_errors(tmp_path, capsys, argv, match):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["plot", str(tmp_path / "x.png"), *argv])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


def test_plot_output_must_be_a_png_in_an_existing_folder(tmp_path, capsys):
    assert cli.main(["plot", str(tmp_path / "x.jpg")]) == 2
    assert "OUT must end in .png" in capsys.readouterr().err
    assert cli.main(["plot", str(tmp_path / "missing" / "x.png")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_plot_without_matplotlib_names_the_extra(tmp_path, capsys, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name, *a))
    out = tmp_path / "x.png"
    assert cli.main(["plot", str(out)]) == 2
    err = capsys.readouterr().err
    assert err == "glinterp: error: glinterp plot needs matplotlib, which is not installed: " \
                  "pip install 'glinterp[plot]'\n"
    assert not out.exists()


def test_a_plot_that_fails_while_saving_leaves_the_file_there_as_it_was(tmp_path, capsys, monkeypatch):
    # The PNG is encoded in memory and renamed into place (viewer/output.py): a full disk
    # in the middle of the write leaves the previous plot whole, and no temporary file.
    out = tmp_path / "motion.png"
    out.write_bytes(b"the previous plot")
    import matplotlib.figure

    def half_a_png_then_a_full_disk(figure, stream, **options):
        stream.write(b"\x89PNG half")
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", half_a_png_then_a_full_disk)
    assert cli.main(["plot", str(out)]) == 2
    assert f"cannot write OUT {out}: No space left on device" in capsys.readouterr().err
    assert out.read_bytes() == b"the previous plot"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["motion.png"]
