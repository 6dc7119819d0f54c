"""Tests of railvib.shells.plotting: paper-style band-spectrum axes and atomic figure saving."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from railvib.physics.bands import band_centres, band_edges  # noqa: E402
from railvib.shells.plotting import (  # noqa: E402
    FREQUENCY_TICKS,
    PAPER_MARKERS,
    new_figure,
    plot_band_spectrum,
    save_figure,
    third_octave_axes,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def example_figure():
    fig, ax = new_figure()
    third_octave_axes(ax, quantity="Velocity", unit="mm/s")
    centres = band_centres()
    for k, distance in enumerate((3, 5, 10, 20, 30, 50)):
        values = 1e-2 / (1.0 + k) * np.exp(-((np.log(centres / 16.0)) ** 2) / (2.0 + k))
        plot_band_spectrum(ax, centres, values, label=f"x = {distance} m")
    ax.legend()
    return fig, ax


def test_railvib_imports_without_matplotlib():
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "import railvib.shells.plotting, railvib.physics.bands, railvib.physics.irregularity\n"
        "try:\n"
        "    railvib.shells.plotting.new_figure()\n"
        "except ImportError:\n"
        "    print('lazy')\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "lazy"


def test_third_octave_axes_look_like_the_paper():
    fig, ax = new_figure()
    assert third_octave_axes(ax, quantity="Force", unit="kN") is ax
    assert ax.get_xscale() == "log"
    assert ax.get_yscale() == "log"
    lower, upper = band_edges()
    assert ax.get_xlim() == pytest.approx((lower[0], upper[-1]))
    ticks = ax.get_xticks()
    np.testing.assert_allclose(ticks, [1, 2, 4, 8, 16, 31.5, 63, 125, 250])
    formatter = ax.xaxis.get_major_formatter()
    labels = [formatter(t, i) for i, t in enumerate(FREQUENCY_TICKS)]
    assert labels == ["1", "2", "4", "8", "16", "31.5", "63", "125", "250"]
    assert ax.get_xlabel() == "Frequency (Hz)"
    assert ax.get_ylabel() == "Force (kN)"
    assert any(line.get_visible() for line in ax.get_xgridlines())


def test_band_spectrum_markers_follow_the_paper_order():
    fig, ax = example_figure()
    lines = ax.get_lines()
    assert [line.get_marker() for line in lines] == list(PAPER_MARKERS)
    assert lines[0].get_markerfacecolor() == "none"  # open squares like the paper
    assert [line.get_label() for line in lines][:2] == ["x = 3 m", "x = 5 m"]
    line = plot_band_spectrum(ax, [10.0, 20.0], [1.0, 2.0], label="diamond", marker="◊")
    assert line.get_marker() == "D"
    line = plot_band_spectrum(ax, [10.0, 20.0], [1.0, 2.0], label="triangle", marker="∆")
    assert line.get_marker() == "^"


def test_zero_bands_are_gaps_not_errors():
    fig, ax = new_figure()
    third_octave_axes(ax, quantity="Irregularity", unit="mm")
    line = plot_band_spectrum(ax, [10.0, 12.5, 16.0], [1.0, 0.0, 2.0], label="with a zero")
    data = line.get_ydata()
    assert np.ma.is_masked(data)
    assert np.ma.getmaskarray(data).tolist() == [False, True, False]


def test_save_figure_writes_a_png_atomically(tmp_path):
    fig, _ = example_figure()
    target = tmp_path / "spectrum.png"
    assert save_figure(fig, target) == target
    data = target.read_bytes()
    assert data.startswith(PNG_MAGIC)
    assert len(data) > 10_000
    assert sorted(os.listdir(tmp_path)) == ["spectrum.png"]  # no temporary file left
    assert target.stat().st_mode & 0o777 == 0o644
    # Overwriting keeps the mode of the existing file.
    os.chmod(target, 0o640)
    save_figure(fig, str(target), dpi=50)
    assert target.stat().st_mode & 0o777 == 0o640
    assert target.read_bytes().startswith(PNG_MAGIC)
    save_figure(fig, tmp_path / "spectrum.svg")
    assert (tmp_path / "spectrum.svg").read_text().lstrip().startswith("<?xml")
    assert sorted(os.listdir(tmp_path)) == ["spectrum.png", "spectrum.svg"]


def test_failed_save_leaves_no_partial_file(tmp_path, monkeypatch):
    fig, _ = example_figure()
    target = tmp_path / "figure.png"
    target.write_bytes(b"old content")

    def broken_savefig(handle, **kwargs):
        handle.write(b"\x89PNG half")
        raise RuntimeError("disk full")

    monkeypatch.setattr(fig, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk full"):
        save_figure(fig, target)
    assert target.read_bytes() == b"old content"
    assert os.listdir(tmp_path) == ["figure.png"]


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda fig, ax: third_octave_axes(ax, quantity="", unit="m"), "quantity must be a non"),
        (lambda fig, ax: third_octave_axes(ax, quantity="v", unit=3), "unit must be a non-empty"),
        (lambda fig, ax: third_octave_axes(None, quantity="v", unit="m"), "ax must be"),
        (lambda fig, ax: plot_band_spectrum(ax, [1, 2], [1], label="a"), "values must have"),
        (lambda fig, ax: plot_band_spectrum(ax, [0, 2], [1, 1], label="a"), "centres must lie"),
        (lambda fig, ax: plot_band_spectrum(ax, [1, 2], [1, -1], label="a"), "values must lie"),
        (lambda fig, ax: plot_band_spectrum(ax, [1, 2], [1, np.nan], label="a"), "values must be"),
        (lambda fig, ax: plot_band_spectrum(ax, [1, 2], [1, 1], label=""), "label must be"),
        (lambda fig, ax: plot_band_spectrum(ax, [1], [1], label="a", marker="*"), "marker must"),
        (lambda fig, ax: save_figure(ax, "x.png"), "fig must be a matplotlib Figure"),
        (lambda fig, ax: save_figure(fig, "x.bmp"), "path must end in one of"),
        (lambda fig, ax: save_figure(fig, "/nonexistent-folder/x.png"), "existing folder"),
        (lambda fig, ax: save_figure(fig, 3), "path must be a file path"),
        (lambda fig, ax: save_figure(fig, "x.png", dpi=0), "dpi must lie in"),
        (lambda fig, ax: new_figure(0, 1), "nrows must be an integer"),
        (lambda fig, ax: new_figure(width=-1.0), "width must lie in"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(call, match):
    fig, ax = new_figure()
    with pytest.raises(ValueError, match=match):
        call(fig, ax)
