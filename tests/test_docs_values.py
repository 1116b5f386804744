"""docs/results.md's numbers cannot go stale: its generated tables are what docs/values/ says, and
the 2D studies behind them, rerun (their test cases, docs/values/tables.yaml), give those values
within the stated tolerances (scripts/docs_values.py)."""

from __future__ import annotations

import dataclasses
import importlib.util
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
_spec = importlib.util.spec_from_file_location("docs_values", ROOT / "scripts" / "docs_values.py")
docs_values = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(docs_values)
SPEC = docs_values.load_spec()


def test_every_generated_table_is_the_values_files():
    assert docs_values.check(SPEC) == []


def test_a_table_edited_by_hand_is_found(tmp_path):
    doc = tmp_path / "docs" / "results.md"
    doc.parent.mkdir()
    text = (ROOT / "docs" / "results.md").read_text()
    row = next(line for line in docs_values.render_table(SPEC, "constriction_profile_2d") if line.startswith("| 6 |"))
    assert row in text
    doc.write_text(text.replace(row, row.replace("stopped", "completed", 1)))
    problems = docs_values.check(SPEC, root=tmp_path)
    assert len(problems) == 1 and "edited by hand" in problems[0], problems
    doc.write_text(text.replace(docs_values.END.format(name="constriction_profile_2d"), ""))  # a marker lost
    assert docs_values.check(SPEC, root=tmp_path)


def test_a_value_edited_by_hand_is_found(tmp_path):
    """The values file is compared with a fresh run: here its own values stand for the run."""
    values = tmp_path / "values"
    shutil.copytree(ROOT / "docs" / "values", values)
    fresh = docs_values.load_values("constriction_profile_2d")
    assert docs_values.compare(SPEC, "constriction_profile_2d", fresh, values) == []
    path = docs_values.values_path("constriction_profile_2d", values)
    path.write_text(path.read_text().replace("h_over_g: 0.356509", "h_over_g: 0.384"))
    problems = docs_values.compare(SPEC, "constriction_profile_2d", fresh, values)
    assert len(problems) == 1 and "h_over_g" in problems[0] and "half_width=6" in problems[0], problems
    path.write_text(path.read_text().replace("closure_tau: 1.88125", "closure_tau: null", 1))
    assert any("closure_tau" in p for p in docs_values.compare(SPEC, "constriction_profile_2d", fresh, values))


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n, s in SPEC["studies"].items() if s["make"] == "2d"])
def test_the_2d_studies_give_the_documented_values(name, tmp_path):
    """The study's test cases run again as shipped (the same ids, so the same scenes) match its
    documented values: status, closure and every column within its tolerance."""
    from vfurrow_fenicsx.api import load_study, run_study

    study = load_study(ROOT / SPEC["studies"][name]["file"])
    test = SPEC["studies"][name]["test"]
    cases = study.cases if test == "all" else [c for c in study.cases if docs_values.case_label(c.id) in test]
    assert test == "all" or len(cases) == len(test), "a test case of docs/values/tables.yaml is not in the study"
    cases = [dataclasses.replace(c, index=i) for i, c in enumerate(cases)]  # a study's indices count its own cases
    result = run_study(dataclasses.replace(study, cases=cases), tmp_path / name)  # in this process, one at a time
    assert result.status in (0, 1, 3), result.statuses()  # a documented failure (alpha_2d_rate_sum at 0) is compared too
    fresh = docs_values.read_folder(SPEC, name, tmp_path / name)
    labels = [docs_values.case_label(c.id) for c in cases]
    assert docs_values.compare(SPEC, name, fresh, only=labels) == []
