"""The report command: the paper's figures and report.md of a tiny hand-made study and of one run."""

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, assert_talk_ready, scene
from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.post.report import ReportError, load_cases, reference_case, summary_table, write_report
from vfurrow_fenicsx.post.report.embryo import time_picks
from vfurrow_fenicsx.runs.runner import run

KEYS = ["geometry.dimension", "active.alpha", "yolk.volume_fraction"]
# id -> (base, swept values as summary.csv writes them)
CASES = {
    "000_3d_alpha=4": (COARSE_3D, ("3", "4", "0")),
    "001_2d_alpha=4": (COARSE_2D, ("2", "4", "0")),
    "002_2d_alpha=4_f=0.025": (COARSE_2D, ("2", "4", "0.025")),
    "003_2d_alpha=inf": (COARSE_2D, ("2", "inf", "0")),
}
FIGURES = ["sections", "section_2d_3d", "alpha", "sweep", "window", "yolk_sections", "stress", "embryo_3d"]


def summary_row(root: Path, case: str, values: tuple[str, ...]) -> dict[str, str]:
    """A summary.csv row as the study runner writes it, made from the case folder."""
    folder = root / "cases" / case
    row = {"case": case, "folder": f"cases/{case}", **dict(zip(KEYS, values))}
    if not (folder / "run.json").is_file():
        return {**row, "status": "missing"}
    record = json.loads((folder / "run.json").read_text())
    with open(folder / "observables.csv", newline="") as f:
        observed = list(csv.DictReader(f))
    closed = [r["tau"] for r in observed if float(r["furrow_closed"]) == 1.0]
    row.update(status=record["status"], reason=record["reason"], wall_time=f"{record['wall_time']:.6g}",
               newton_iterations=str(sum(s["iterations"] for s in record["steps"])),
               closure_tau=closed[0] if closed else "", tau_reached=f"{record['tau_reached']:.6g}")
    row.update({k: v for k, v in observed[-1].items() if k != "step" and k not in row})
    return row


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("study")
    (root / "study.yaml").write_text("name: tiny_report_study\nbase: none\n")
    for case, (base, values) in CASES.items():
        overrides = [f"{k}={v}" for k, v in zip(KEYS[1:], values[1:])]
        assert run(scene(base, *overrides), root / "cases" / case, MPI.COMM_WORLD).ok
    rows = [summary_row(root, case, values) for case, (_, values) in CASES.items()]
    rows.append(summary_row(root, "004_not_run", ("2", "6", "0")))  # listed, never run
    columns = list(dict.fromkeys(k for row in rows for k in row))
    with open(root / "summary.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval="")
        writer.writeheader()
        writer.writerows(rows)
    return root


def assert_figure(out: Path, stem: str, saved: dict) -> None:
    png, pdf = out / f"{stem}.png", out / f"{stem}.pdf"
    assert_talk_ready(saved[png.name], png)
    assert pdf.is_file() and pdf.stat().st_size > 5_000, pdf


@pytest.mark.slow
def test_report_of_a_study(study, tmp_path, capsys, saved):
    out = tmp_path / "report"
    assert main(["report", str(study), "--output", str(out)]) == 0
    assert "wrote report.md" in capsys.readouterr().out
    for stem in FIGURES:
        assert_figure(out, stem, saved)
    text = (out / "report.md").read_text()
    assert text.startswith("# Report: tiny_report_study")
    for stem in FIGURES:
        assert f"]({stem}.png)" in text and f"]({stem}.pdf)" in text
    assert "| case | geometry.dimension | active.alpha | yolk.volume_fraction | status | h (um) | g (um) | h/g |" in text
    with open(study / "summary.csv", newline="") as f:
        rows = {r["case"]: r for r in csv.DictReader(f)}
    for case in CASES:
        row = rows[case]
        assert f"[{case}](../../" in text or f"[{case}](" in text
        line = next(ln for ln in text.splitlines() if ln.startswith(f"| [{case}]"))
        assert "| completed |" in line
        assert f"| {float(row['h']):.1f} | {float(row['g']):.1f} | {float(row['h_over_g']):.3f} |" in line
    assert "| 004_not_run | 2 | 6 | 0 | missing | - |" in text
    assert "f = +0.025 against f = 0" in text  # the stress change in the text
    # every figure is drawn but the closure map (its 2D rays go in two directions only: alpha 4, inf)
    # and the sensitivities (no case has a sensitivities.csv)
    not_drawn = [line for line in text.split("## Figures not drawn")[-1].splitlines() if line.startswith("- ")]
    assert len(not_drawn) == 2 and not_drawn[0].startswith("- The closure map (`closure_map`): no rays")
    assert not_drawn[1].startswith("- Sensitivities (`sensitivities`): no case has a sensitivities.csv")
    # the 2D cases at alpha 4 and inf are an alpha sweep: its closed window, against the paper's 4-5
    closed = "4" if float(rows["001_2d_alpha=4"]["furrow_closed"]) > 0 else "none"
    assert "| alpha sweep | closed at alpha | the paper's window |" in text
    assert any(ln.startswith("| 2D") and f"| {closed}" in ln and "(4-5)" in ln for ln in text.splitlines())


def test_closed_window_text():
    from vfurrow_fenicsx.post.report import Case, closed_window

    def case(alpha, closed):
        return Case(f"a{alpha}", Path("."), {}, {"status": "completed", "furrow_closed": "1" if closed else "0",
                                              "closure_tau": "1.5" if closed else "",
                                              "geometry.dimension": "3"})

    cases = [case(a, c) for a, c in ((1, False), (2, False), (3, True), (4, True), (5, True), (6, True), (8, False))]
    for c in cases:
        c.values["active.alpha"] = c.id[1:]
        c.values["geometry.dimension"] = "3"
    assert closed_window(cases) == ("3-6", True)
    cases[0].row.update(furrow_closed="1", closure_tau="1.9")
    assert closed_window(cases) == ("1, 3-6", False)


def test_report_defaults_and_reference_case(study):
    cases = load_cases([study])
    assert [c.id for c in cases.cases][:2] == ["000_3d_alpha=4", "001_2d_alpha=4"]
    assert reference_case(cases).id == "000_3d_alpha=4"
    assert reference_case(cases, "003_2d_alpha=inf").alpha == float("inf")
    with pytest.raises(ReportError, match="no case 'nope'"):
        reference_case(cases, "nope")


@pytest.mark.slow
def test_report_of_a_single_run(study, saved):
    folder = study / "cases" / "000_3d_alpha=4"
    paths = write_report([folder])
    out = folder / "report"
    assert paths[-1] == out / "report.md"
    for stem in ("sections", "yolk_sections", "embryo_3d"):
        assert_figure(out, stem, saved)
    text = (out / "report.md").read_text()
    assert "| 000_3d_alpha=4 |" not in text and "[000_3d_alpha=4](" in text and "| completed |" in text
    assert "## Figures not drawn" in text
    for stem in ("section_2d_3d", "alpha", "window", "stress"):
        assert f"(`{stem}`)" in text and not (out / f"{stem}.png").exists()


def test_merged_run_folders_are_told_apart_by_the_key_that_differs(study, tmp_path):
    # two run folders alike but for yolk.volume_fraction: each case named once, titled by f, a column for f
    folders = [study / "cases" / "001_2d_alpha=4", study / "cases" / "002_2d_alpha=4_f=0.025"]
    cases = load_cases(folders)
    assert [c.id for c in cases.cases] == ["001_2d_alpha=4", "002_2d_alpha=4_f=0.025"]
    assert cases.keys == ["yolk.volume_fraction"]
    assert [cases.label(c) for c in cases.cases] == ["volume_fraction = 0", "volume_fraction = 0.025"]
    table = summary_table(cases, tmp_path)
    assert "| case | yolk.volume_fraction | status |" in table
    assert "| 0.025 | completed |" in table
    # where each case's equilibrium first became a saddle: these 2D half rings stay stable
    head, _, *body = table.splitlines()
    at = [c.strip() for c in head.split("|")].index("unstable from (tau)")
    assert [[c.strip() for c in line.split("|")][at] for line in body[:2]] == ["-", "-"]


@pytest.mark.slow
def test_merged_report_figures(study, tmp_path, saved):
    folders = [study / "cases" / "001_2d_alpha=4", study / "cases" / "002_2d_alpha=4_f=0.025"]
    write_report(folders, tmp_path)
    for stem in ("sections", "stress"):
        assert_figure(tmp_path, stem, saved)
    titles = [ax.get_title() for ax in saved["sections.png"].axes if ax.get_visible()]
    assert [t.splitlines()[0] for t in titles] == ["volume_fraction = 0", "volume_fraction = 0.025"]
    legend = [t.get_text() for t in saved["stress.png"].legends[0].get_texts()]
    assert legend[1].startswith("f = +0.025, tau = ")  # the case named once, by its f


@pytest.mark.parametrize("make", [lambda p: p / "missing", lambda p: p])
def test_bad_folder_exits_2_with_one_line(tmp_path, capsys, make):
    assert main(["report", str(make(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1


def test_time_picks():
    assert time_picks([0.2, 0.4]) == [None, 0, 1]
    assert time_picks([0.5]) == [None, 0]
    assert time_picks([0.1 * k for k in range(1, 20)]) == [None, 11, 18]


# --------------------------------------------------------------------------- pictures for a talk
HASH = re.compile(r"_[0-9a-f]{8}\b")


@pytest.fixture(scope="module")
def thickness_study(tmp_path_factory) -> Path:
    """A real study (the study command) of three 2D cases sweeping geometry.thickness (not alpha)."""
    import yaml

    if MPI.COMM_WORLD.size > 1:
        pytest.skip("a serial study")
    root = tmp_path_factory.mktemp("thickness")
    path = root / "thickness.yaml"
    path.write_text(yaml.safe_dump({"name": "thickness_sweep", "scene": {},
                                    "set": [*COARSE_2D, "vitelline.enabled=true"],
                                    "sweep": [{"product": {"geometry.thickness": [24, 28, 32]}}]}))
    assert main(["study", str(path), "--output", str(root / "out"), "-q"]) in (0, 3)
    return root / "out"


def _texts(fig) -> list[str]:
    """Every title of the figure: the suptitle and each axes' title and legend entries."""
    texts = [fig._suptitle.get_text()] if fig._suptitle else []
    for ax in fig.axes:
        texts.append(ax.get_title())
        if ax.get_legend():
            texts += [t.get_text() for t in ax.get_legend().get_texts()]
    return texts


def test_a_non_alpha_sweep_is_plotted_against_its_key_with_its_unit(thickness_study, tmp_path, saved):
    out = tmp_path / "report"
    write_report([thickness_study], out)
    assert_figure(out, "sweep", saved)
    fig = saved["sweep.png"]
    panels = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title().split(" against ")[0] for ax in panels] == ["h/g", "h", "g", "closure tau"]
    for ax in panels:
        assert ax.get_title().endswith("against thickness = 24, 28, 32 um"), ax.get_title()
        assert ax.get_xlabel() == "geometry.thickness (um)"
        (line,) = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 1]  # one curve: every case
        assert list(line.get_xdata()) == [24.0, 28.0, 32.0]
    if not any(c.closed for c in load_cases([thickness_study]).cases):  # the coarse ring at tau 0.6 stays open
        assert [t.get_text() for t in panels[3].texts] == ["no case closed"]
    h_over_g = [ln for ln in panels[0].get_lines() if len(ln.get_xdata()) > 1][0].get_ydata()
    cases = load_cases([thickness_study])
    assert list(h_over_g) == pytest.approx([c.final("h_over_g") for c in sorted(
        cases.cases, key=lambda c: float(c.value("geometry.thickness")))])
    # the sections' panels: titled by the swept key, value and unit, no hash id anywhere
    texts = _texts(saved["sections.png"])
    assert [t.splitlines()[0] for t in texts[1:]] == [f"thickness = {v} um" for v in (24, 28, 32)]
    for name, figure in saved.items():
        for text in _texts(figure):
            assert not HASH.search(text), f"{name}: {text!r}"
    assert "| geometry.thickness |" in (out / "report.md").read_text()  # the table keeps the ids: links


def test_titles_name_the_swept_keys_and_units_never_hash_ids(study, thickness_study):
    cases = load_cases([thickness_study])
    (case,) = [c for c in cases.cases if c.value("geometry.thickness") == "28"]
    assert HASH.search(case.id)  # the id, e.g. geometry.thickness=28_1a2b3c4d
    assert cases.case_title(case) == "2D, thickness = 28 um"
    assert cases.label(case) == "thickness = 28 um"
    merged = load_cases([study])
    (f_case,) = [c for c in merged.cases if c.id == "002_2d_alpha=4_f=0.025"]
    assert merged.case_title(f_case) == "2D, alpha = 4, volume_fraction = 0.025"  # alpha has no unit, f neither
    from vfurrow_fenicsx.config import unit_of

    assert (unit_of("geometry.thickness"), unit_of("active.alpha"), unit_of("material.E")) == ("um", "-", "Pa")
    assert unit_of("solver.petsc_options.snes_rtol") == "" and unit_of("nope.key") == ""


def test_a_closed_then_stopped_case_is_marked_as_such(thickness_study, tmp_path, saved):
    """A case stopped at the model's limit after its flanks closed: its status says so in the
    table, its section's panel and the sweep's legend (a filled diamond)."""
    import shutil

    root = tmp_path / "study"
    shutil.copytree(thickness_study, root)
    with open(root / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    rows[1].update(status="stopped", reason="a node fold at tau = 0.5 (x, y = 1, -80 um), after the flanks closed",
                   closure_tau="0.4", furrow_closed="1")
    record = json.loads((root / rows[1]["folder"] / "run.json").read_text())
    record.update(status="stopped", limit="a node fold")
    (root / rows[1]["folder"] / "run.json").write_text(json.dumps(record))
    with open(root / "summary.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    out = tmp_path / "report"
    write_report([root], out)
    text = (out / "report.md").read_text()
    assert "| closed, then stopped: a node fold |" in text
    sweep = saved["sweep.png"]
    assert "closed, then stopped at the model's limit" in [t.get_text() for t in sweep.legends[0].get_texts()]
    panels = [t for ax in saved["sections.png"].axes for t in ax.texts]
    assert any(t.get_text().startswith("closed, then stopped: a node fold at tau") for t in panels)


def test_the_drawn_stress_is_smoothed_over_the_section_nodes():
    """A DG0 field alternating by 150 Pa between neighbouring cells of a ring is drawn as its nodal
    mean: no jump of more than a tenth of that between neighbouring points (but at the ends)."""
    from vfurrow_fenicsx.post.report.figures import section_nodal_mean
    from vfurrow_fenicsx.results import Solution

    n = 24  # cells round a half ring, two layers
    angles = np.linspace(0, np.pi, n + 1)
    X = np.array([[r * np.sin(a), -r * np.cos(a), 0.0] for r in (70.0, 80.0, 90.0) for a in angles])
    node = lambda layer, k: layer * (n + 1) + k  # noqa: E731
    cells = np.array([[node(j, k), node(j, k + 1), node(j + 1, k + 1), node(j + 1, k)] for j in (0, 1) for k in range(n)])
    sol = Solution(Path("none.h5"), X, cells, {})
    column = np.arange(2 * n) % n
    dg0 = np.where(column % 2 == 0, -75.0, 75.0) + 2.0 * column  # a slow trend under jumps of about 150 Pa
    assert np.abs(np.diff(dg0[:n])).min() > 140
    ang, val = section_nodal_mean(sol, 2, np.arange(2 * n), dg0)
    assert len(ang) == n + 1 and np.allclose(ang, np.degrees(angles))
    assert np.abs(np.diff(val[1:-1])).max() < 15  # inner nodes: the mean of their two cells per layer
    assert val[0] == pytest.approx(dg0[[0, n]].mean())


@pytest.mark.slow
def test_the_stress_figure_is_drawn_smoothed_and_says_so(study, tmp_path, saved):
    from vfurrow_fenicsx.post.report.figures import figure_stress

    fig, caption = figure_stress(load_cases([study]))
    ax = fig.axes[0]
    assert "averaged to the section's nodes" in ax.get_ylabel() and "smoothed" in caption
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]  # not the zero line
    assert len(curves) == 2
    for line in curves:
        assert line.get_drawstyle() == "default"  # a line through the nodes, not the cells' steps
    # on the coarse ring too: the drawn curve jumps less between neighbours than the cell values do
    from vfurrow_fenicsx.post.report.figures import _thickness_mean
    from vfurrow_fenicsx.post.section_drawing import cell_field, cut_cells, last_written

    case = next(c for c in load_cases([study]).cases if c.id == "001_2d_alpha=4")
    sol = case.solution()
    cells, angles = cut_cells(sol, case.scene)
    _, dg0 = _thickness_mean(angles, cell_field(sol, "sigma_circumferential", last_written(sol))[cells])
    drawn = curves[0].get_ydata()
    assert np.abs(np.diff(drawn)).max() < np.abs(np.diff(dg0)).max()
