"""tools/plot_filter_report.py on a real compile report: the physics check's plots and animation.

gaitc writes the report (the real writer; skipped without it) with its own plotting turned off, and the
tests run the plot script on it the way gaitc does, so that a failure points at the script.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PLOT_SCRIPT = Path(__file__).resolve().parents[2] / "tools" / "plot_filter_report.py"
#: Bound on one filtered compile of the built-in walk with its physics check (seconds on one core).
COMPILE_TIMEOUT_S = 300
#: Bound on one run of the plot script (nine plots and a GIF of a few dozen frames).
PLOT_TIMEOUT_S = 180
CHECK_PLOTS = ("zmp_check.png", "torques_check.png", "walk.gif")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
GIF_MAGIC = b"GIF89a"

pytest.importorskip("matplotlib")
Image = pytest.importorskip("PIL.Image")


@pytest.fixture(scope="module")
def report(gaitc: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The report of the built-in walk's default compile (physics check included), without plots. Once for
    the module (the filter takes most of a minute); each test copies it before plotting."""
    out = tmp_path_factory.mktemp("compiled")
    subprocess.run([str(gaitc), "compile", "--motion", "builtin", "-q", "--report", str(out / "walk.report"), "-o",
                    str(out / "walk.gtbl")], check=True, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S,
                   env={**os.environ, "GAITC_PLOT_SCRIPT": str(out / "no-plot-script")})
    return out / "walk.report"


def plot(directory: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-B", str(PLOT_SCRIPT), str(directory)], capture_output=True, text=True,
                          timeout=PLOT_TIMEOUT_S)


def test_check_plots_and_animation(report: Path, tmp_path: Path) -> None:
    """Protects the report's physics check figures: with a check in report.json the script draws the
    measured-vs-planned ZMP and torque plots (PNG) and the stick-figure animation (a GIF with one frame
    per row of check_frames.csv), and index.html shows them under the check's verdict."""
    d = tmp_path / "walk.report"
    shutil.copytree(report, d)
    done = plot(d)
    assert done.returncode == 0, done.stderr
    for name in ("zmp_check.png", "torques_check.png"):
        assert (d / name).read_bytes()[:8] == PNG_MAGIC, name
    gif = d / "walk.gif"
    assert gif.read_bytes()[:6] == GIF_MAGIC
    frames = len((d / "check_frames.csv").read_text().splitlines()) - 1
    with Image.open(gif) as image:
        assert image.n_frames == frames
    check = json.loads((d / "report.json").read_text())["physics_check"]
    page = (d / "index.html").read_text()
    assert check["summary"] in page
    for name in CHECK_PLOTS:
        assert f'<img src="{name}">' in page, name
    assert not list(d.glob(".*.tmp")) and not list(d.glob(".walk.gif.*")), "no temporary file is left"


def test_report_without_check(report: Path, tmp_path: Path) -> None:
    """Protects the --no-check report: with physics_check null (and no check series) the script draws
    the filter's plots only, no check plot or animation, and index.html says the check was not run."""
    d = tmp_path / "walk.report"
    shutil.copytree(report, d)
    data = json.loads((d / "report.json").read_text())
    for name in (data["physics_check"]["series"], data["physics_check"]["frames"]):
        (d / name).unlink()
    data["physics_check"] = None
    (d / "report.json").write_text(json.dumps(data))
    done = plot(d)
    assert done.returncode == 0, done.stderr
    assert (d / "zmp.png").exists()
    for name in CHECK_PLOTS:
        assert not (d / name).exists(), name
    assert "Physics check</h2><p>not run" in (d / "index.html").read_text()
