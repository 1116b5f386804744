"""The plot command: figures of a real (2D smoke) run, the CLI and its errors."""

from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from mpi4py import MPI

from conftest import assert_talk_ready
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.post.plots import plot_depth_along_body, plot_run, plot_yolk_sections, written_indices
from vfurrow_fenicsx.results import ResultsError, read_run
from vfurrow_fenicsx.runs.runner import run

FIGURES_2D = {"observables.png", "residuals.png", "section.png"}


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("smoke")
    scene = load_scene("configs/smoke.yaml", ["vitelline.enabled=true"])
    assert run(scene, folder, MPI.COMM_WORLD).ok
    return folder


def assert_png(path: Path) -> None:
    assert path.is_file() and path.stat().st_size > 10_000, path
    image = imread(path)
    assert image.ndim == 3 and image.shape[2] in (3, 4)
    assert 300 <= image.shape[0] <= 5000 and 300 <= image.shape[1] <= 5000


def colour_share(path: Path, hex_colour: str) -> float:
    """The share of the image's pixels within a few levels of ``hex_colour``."""
    rgb = imread(path)[..., :3]
    want = np.array([int(hex_colour[k:k + 2], 16) / 255 for k in (1, 3, 5)])
    return float((np.abs(rgb - want).max(axis=-1) < 0.03).mean())


@pytest.mark.slow
def test_plot_run_writes_the_2d_figures(results, saved):
    paths = plot_run(results)
    assert {p.name for p in paths} == FIGURES_2D  # no yolk_sections.png in 2D
    assert all(p.parent == results / "plots" for p in paths)
    for path in paths:
        assert_png(path)
        assert_talk_ready(saved[path.name], path)
    # the section is drawn filled as the report draws it: mesoderm orange, ectoderm blue, yolk grey
    section = results / "plots" / "section.png"
    for colour in ("#e6550d", "#9ecae1"):
        assert colour_share(section, colour) > 0.01, colour
    panels = [ax for ax in saved["section.png"].axes if ax.get_visible()]
    assert len(panels) == len(written_indices(len(read_run(results).solution.times())))  # one per written time


@pytest.mark.slow
def test_cli_plot_with_a_file_prefix(results, tmp_path, capsys):
    assert main(["plot", str(results), "--output", str(tmp_path / "smoke_")]) == 0
    for name in FIGURES_2D:
        assert_png(tmp_path / f"smoke_{name}")
    assert "wrote" in capsys.readouterr().out


@pytest.mark.slow
def test_yolk_sections_figure(tmp_path, saved):
    tau = np.array([0.5, 1.0, 1.5])
    obs = {"tau": tau, "yolk_area_100": 8000 + 100 * tau, "section_z_100": 100 - tau,
           "yolk_area_140": 9800 + 0 * tau, "section_z_140": 140 + 0 * tau}
    path = plot_yolk_sections(obs, {}, tmp_path / "yolk_sections.png")
    assert_png(path)
    assert_talk_ready(saved[path.name], path)


@pytest.mark.slow
def test_depth_along_body_figure(tmp_path, saved):
    tau = np.array([0.5, 1.0, 1.5])
    obs = {"tau": tau, "yolk_area_100": 0 * tau, "section_z_100": 100 + 0 * tau, "h_100": 2 * tau,
           "yolk_area_250": 0 * tau, "section_z_250": 250 + 0 * tau, "h_250": 5 * tau}
    path = plot_depth_along_body(obs, {}, tmp_path / "depth_along_body.png")
    assert_png(path)
    assert_talk_ready(saved[path.name], path)


@pytest.mark.parametrize("make", [lambda p: p / "missing", lambda p: p])
def test_bad_folder_exits_2_with_one_line(tmp_path, capsys, make):
    assert main(["plot", str(make(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1
    with pytest.raises(ResultsError):
        plot_run(make(tmp_path))


def test_written_times_first_thirds_last():
    assert written_indices(0) == []
    assert written_indices(1) == [0]
    assert written_indices(3) == [0, 1, 2]
    assert written_indices(19) == [0, 6, 12, 18]


@pytest.mark.slow
def test_the_section_title_fits_the_figure(tmp_path, saved):
    """A 3D section's title (where, the mirror image, the half body, a study case's long name) was
    clipped at both sides of the two-panel figure: wrapped, its window extent lies inside the figure's."""
    from conftest import COARSE_3D, scene

    if MPI.COMM_WORLD.size > 1:
        pytest.skip("a serial run")
    name = "closure_map_3d_cortex_one_layer/active.alpha=1.19175_yolk.volume_fraction=0.025_9a949759"
    assert run(scene(COARSE_3D, f"name={name}"), tmp_path / "run", MPI.COMM_SELF).ok
    plot_run(tmp_path / "run")
    fig = saved["section.png"]
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    inside = fig.bbox
    assert inside.x0 <= title.x0 and title.x1 <= inside.x1 and inside.y0 <= title.y0 and title.y1 <= inside.y1, (
        title, inside)
    assert name in fig._suptitle.get_text().replace("\n", " ") or name.split("/")[0] in fig._suptitle.get_text()
    assert_talk_ready(fig, tmp_path / "run" / "plots" / "section.png")
