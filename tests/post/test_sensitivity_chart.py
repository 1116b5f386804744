"""The report's tornado chart of sensitivities.csv (post/report/sensitivities.py) and its reader
(results.read_sensitivities): the bars are the file's normalised sensitivities, sorted by size,
the rows the file calls not differentiable hatched; a folder without the file is left out with a
line saying how to make it."""

import csv

import pytest
from matplotlib.patches import Rectangle
from mpi4py import MPI

from conftest import COARSE_2D, assert_talk_ready, scene
from vfurrow_fenicsx.post.report import write_report
from vfurrow_fenicsx.results import MissingData, read_sensitivities
from vfurrow_fenicsx.runs.runner import run
from vfurrow_fenicsx.runs.sensitivity import sensitivity


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert run(scene(COARSE_2D, "load.tau_end=0.9"), out, MPI.COMM_SELF).ok
    return out


def test_a_run_without_sensitivities_reports_how_to_make_them(folder, tmp_path):
    with pytest.raises(MissingData, match="run `sensitivity"):
        read_sensitivities(folder)
    write_report([folder], tmp_path)
    assert "(`sensitivities`): no case has a sensitivities.csv (run `sensitivity RUN_FOLDER` first)" in (
        tmp_path / "report.md").read_text()


def test_the_tornado_chart_draws_the_file_s_normalised_sensitivities(folder, tmp_path, saved):
    sensitivity(folder, keys=["active.alpha", "active.rate_ac", "material.nu"], comm=MPI.COMM_SELF)
    rows = read_sensitivities(folder)
    with open(folder / "sensitivities.csv", newline="") as f:
        assert len(rows) == len(list(csv.DictReader(f))) == 4 * 3  # h, g, h/g, yolk pressure x 3 keys
    # mark one row not differentiable, as a contact flip would
    text = (folder / "sensitivities.csv").read_text().splitlines()
    head = text[0].split(",")
    first = text[1].split(",")
    first[head.index("differentiable")] = "False"
    (folder / "sensitivities.csv").write_text("\n".join([text[0], ",".join(first), *text[2:]]) + "\n")
    write_report([folder], tmp_path)
    fig = saved["sensitivities.png"]
    assert_talk_ready(fig, tmp_path / "sensitivities.png")
    axes = fig.axes
    assert [ax.get_title().split(" at ")[0] for ax in axes] == ["h (depth)", "g (opening)", "h/g", "yolk pressure"]
    for ax, name in zip(axes, ("h", "g", "h_over_g", "yolk_pressure")):
        bars = [p for p in ax.patches if isinstance(p, Rectangle)]
        widths = [b.get_width() for b in bars]
        assert sorted(widths, key=abs) == widths  # the largest on top
        mine = {r.key: r for r in rows if r.observable == name}
        assert sorted(widths) == pytest.approx(sorted(r.normalised for r in mine.values()))
        hatched = [b for b in bars if b.get_hatch()]
        assert len(hatched) == sum(not r.differentiable for r in read_sensitivities(folder) if r.observable == name)
    assert "Hatched: not differentiable there" in (tmp_path / "report.md").read_text()


def test_the_closure_tau_panel_says_where_its_slope_is_taken(folder, tmp_path, saved):
    sensitivity(folder, keys=["active.alpha", "material.nu"], observables=["h"], comm=MPI.COMM_SELF)
    with open(folder / "sensitivities.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    fields = list(rows[0])
    for r in rows[:2]:  # as closure_sensitivities writes them: J the located tau, tau the bracket's open end
        rows.append({**r, "observable": "closure_tau", "tau": "1.2207", "observable_value": "1.2208",
                     "dJ_dp": "0.05", "normalised": repr(float(r["value"]) / 1.2208 * 0.05)})
    with open(folder / "sensitivities.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    assert read_sensitivities(folder)[-1].observable_value == 1.2208
    write_report([folder], tmp_path)
    titles = [ax.get_title() for ax in saved["sensitivities.png"].axes]
    assert titles[1] == "closure tau 1.221 (slope at tau 1.221)"
    assert "open end of its closure bracket" in (tmp_path / "report.md").read_text()


def test_the_caption_says_how_the_rows_were_computed_and_which_have_no_number(folder, tmp_path, saved):
    """A geometric key by differences of full runs, the contact reaction directly, and a key at the end
    of its range (no number: named with its note, not silently left out)."""
    sensitivity(folder, keys=["active.alpha", "geometry.thickness", "geometry.border_width"],
                observables=["h", "contact_reaction_total"], comm=MPI.COMM_SELF)
    write_report([folder], tmp_path)
    text = (tmp_path / "report.md").read_text()
    assert "geometry.border_width, geometry.thickness: no shape derivative, the central difference of two full runs" in text
    assert "contact_reaction_total: directly, one tangent of the state per key" in text
    assert "No number: geometry.border_width (h, contact_reaction_total): p +- 0.0001 |p| leaves the key's range" in text
    # no membrane here: nothing held, the reaction 0 and so no relative change, said with its raw slope
    assert "At J = 0 (no relative change), no bar: active.alpha (contact_reaction_total): dJ/dp = 0" in text
    h, reaction = saved["sensitivities.png"].axes
    assert [t.get_text() for t in h.get_yticklabels()] == ["active.alpha", "geometry.thickness"]  # the larger on top
    assert [t.get_text() for t in reaction.texts] == ["no relative number\n(see the caption)"]
