"""The report command: the paper's figures and report.md of a tiny hand-made study and of one run."""

import csv
import json
from pathlib import Path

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
FIGURES = ["sections", "section_2d_3d", "alpha", "window", "yolk_sections", "stress", "embryo_3d"]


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
    # every figure is drawn but the closure map: its 2D rays go in two directions only (alpha 4, inf)
    not_drawn = [line for line in text.split("## Figures not drawn")[-1].splitlines() if line.startswith("- ")]
    assert len(not_drawn) == 1 and not_drawn[0].startswith("- The closure map (`closure_map`): no rays")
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


@pytest.mark.slow
def test_merged_report_figures(study, tmp_path, saved):
    folders = [study / "cases" / "001_2d_alpha=4", study / "cases" / "002_2d_alpha=4_f=0.025"]
    write_report(folders, tmp_path)
    for stem in ("sections", "stress"):
        assert_figure(tmp_path, stem, saved)
    titles = [ax.get_title() for ax in saved["sections.png"].axes if ax.get_visible()]
    assert [t.splitlines()[0] for t in titles] == ["volume_fraction = 0", "volume_fraction = 0.025"]
    legend = [t.get_text() for t in saved["stress.png"].legends[0].get_texts()]
    assert legend[1].startswith("f = +0.025 (002_2d_alpha=4_f=0.025), tau = ")  # the case named once


@pytest.mark.parametrize("make", [lambda p: p / "missing", lambda p: p])
def test_bad_folder_exits_2_with_one_line(tmp_path, capsys, make):
    assert main(["report", str(make(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1


def test_time_picks():
    assert time_picks([0.2, 0.4]) == [None, 0, 1]
    assert time_picks([0.5]) == [None, 0]
    assert time_picks([0.1 * k for k in range(1, 20)]) == [None, 11, 18]
