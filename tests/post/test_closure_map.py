"""The closure map read off rays: each schedule reading's window, on a synthetic map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vfurrow_fenicsx.post.report.closure_map import SCHEDULES, Ray, groups, schedule_window, window_text


def _ray(alpha: float, closure: float, reached: float, ending: str = "closed") -> Ray:
    """A unit-speed ray at the angle atan(alpha) from the omega_el axis (rate_norm = 1)."""
    theta = math.pi / 2 if math.isinf(alpha) else math.atan(alpha)
    d = (1.0, 0.0) if math.isinf(alpha) else (math.sin(theta), math.cos(theta))
    tau = np.linspace(0.0, reached, 5)
    return Ray("m", 2, alpha, d, d[0] * tau, d[1] * tau, 0.1 * tau, closure, reached, ending)


def test_a_schedule_lines_window_off_a_synthetic_map():
    """Rays that close at distance 1 from the origin, but for alpha 0 (never) and alpha 8 (at 3):
    each line's window is the rays whose closure comes before they cross it."""
    rays = [_ray(0.0, math.nan, 2.5, "open"), _ray(1.0, 1.0, 1.0), _ray(4.0, 1.0, 1.0), _ray(8.0, 3.0, 3.0),
            _ray(math.inf, math.nan, 0.8, "limit")]
    fixed_ac = schedule_window(rays, SCHEDULES["fixed rate_ac"])  # omega_ac = 1.14
    # alpha 0 never reaches omega_ac > 0; alpha 1 crosses at tau 1.61 (> 1: closed); alpha 4 at 1.175;
    # alpha 8 at 1.149 < 3: open there; alpha inf ended at 0.8 before crossing at 1.14
    assert fixed_ac == {"closed": [1.0, 4.0], "open": [8.0], "ended": [math.inf], "never": [0.0]}
    fixed_el = schedule_window(rays, SCHEDULES["fixed rate_el"])  # omega_el = 0.285
    # alpha 1 crosses at 0.403 < 1: open; alpha 4 at 1.175 (closed at 1: closed); alpha 8 at 2.3 < 3: open;
    # alpha 0 at 0.285, reached 2.5: open; alpha inf never crosses
    assert fixed_el == {"closed": [4.0], "open": [0.0, 1.0, 8.0], "ended": [], "never": [math.inf]}
    fixed_sum = schedule_window(rays, SCHEDULES["fixed sum"])  # omega_ac + omega_el = 1.425
    assert fixed_sum["closed"] == [1.0, 4.0] and fixed_sum["open"] == [0.0, 8.0] and fixed_sum["ended"] == [math.inf]
    assert window_text(rays, fixed_ac["closed"]) == "1-4"
    assert window_text(rays, []) == "none"
    assert window_text(rays, [0.0, 4.0, 8.0]) == "0, 4-8"


def test_the_paper_point_lies_on_every_schedule_line():
    for a, b, c in SCHEDULES.values():
        assert math.isclose(a * 1.14 + b * 0.285, c)


@pytest.mark.slow
def test_a_small_map_is_drawn_from_its_study(tmp_path):
    """Three rays of a coarse ring through the study runner, read back and drawn."""
    from vfurrow_fenicsx.post.report import load_cases
    from vfurrow_fenicsx.post.report.closure_map import figure_closure_map, map_table, rays
    from vfurrow_fenicsx.study.file import load_study
    from vfurrow_fenicsx.study.runner import run_study

    study_file = tmp_path / "map.yaml"
    study_file.write_text(
        "scene: {geometry: {dimension: 2}, mesh: {size: 12}}\n"
        # the coarse ring's corners fold before its flanks meet: the map's drawing, not that, is tested here
        "set: [active.rate_norm=1, load.tau_end=1.6, load.steps=8, load.stop_at_closure=true, load.check_node_det_F=false]\n"
        "sweep: {active.alpha: [1, 4, inf]}\n")
    assert run_study(load_study(study_file), tmp_path / "out") in (0, 1, 3)  # 3: a ray stopped at its fold
    cases = load_cases([tmp_path / "out"])
    found = rays(cases)
    assert len(found) == 3 and {r.model for r in found} == {"today's element: one Q1 layer"}
    for ray in found:
        assert math.hypot(*ray.direction) == pytest.approx(1.0, rel=1e-9)  # rate_norm = 1: tau is the distance
    closed = [r for r in found if r.ending == "closed"]
    assert closed and all(r.tau_reached >= r.closure_tau for r in closed)
    fig, caption = figure_closure_map(cases)
    assert len(fig.axes) == 2 and "ray" in caption  # one panel and its colour bar
    assert "| today's element: one Q1 layer | 2D | 3 |" in map_table(cases)


def test_cases_at_one_alpha_are_no_map():
    """A study that varies another key at one alpha (a profile, the yolk) draws no closure map."""
    same = [_ray(4.0, 1.2, 1.2), _ray(4.0, 1.3, 1.3), _ray(4.0, 1.1, 1.1)]
    assert groups(same) == {}
    assert list(groups([*same, _ray(1.0, 1.0, 1.0), _ray(2.0, 1.1, 1.1)])) == [("m", 2)]


def test_a_case_s_plane_is_the_one_whose_loads_it_moves():
    from vfurrow_fenicsx.post.report.closure_map import PLANES, plane_of

    zeros, ramp = np.zeros(3), np.array([0.1, 0.2, 0.3])
    strains = {"omega_ac": ramp, "omega_el": 0.25 * ramp, "apical_tension": zeros, "lateral_stress": zeros}
    forces = {"omega_ac": zeros, "omega_el": zeros, "apical_tension": 1e4 * ramp, "lateral_stress": zeros}
    assert plane_of(strains) is PLANES[0] and plane_of(forces) is PLANES[1]
    assert plane_of({**forces, "apical_tension": zeros}) is None  # a passive run is no ray
    assert plane_of({"omega_ac": zeros}) is None


def _force_ray(tension: float, stress: float, closure: float, reached: float, ending: str) -> Ray:
    from vfurrow_fenicsx.post.report.closure_map import PLANES

    tau = np.linspace(0.0, reached, 5)
    alpha = tension / stress if stress else math.inf
    return Ray("m, driven by forces", 2, alpha, (tension, stress), tension * tau, stress * tau, 0.1 * tau, closure,
               reached, ending, PLANES[1])


def test_a_map_of_the_forces_plane_is_drawn_on_its_own_axes_and_tabulated(monkeypatch):
    """Three force rays: one closes, one creases, one stays open; no schedule lines, no paper point;
    report.md's force table gives the forces where each closed or ended."""
    from vfurrow_fenicsx.post.report import closure_map

    found = [_force_ray(40000, 0, math.nan, 0.9, "crease"), _force_ray(30000, 3000, 0.8, 0.8, "closed"),
             _force_ray(0, 6000, math.nan, 1.0, "open")]
    monkeypatch.setattr(closure_map, "rays", lambda study: found)
    study = type("Study", (), {"title": "forces"})()
    assert closure_map.map_table(study) == ""  # no schedule reading on the forces' plane
    table = closure_map.force_map_table(study).splitlines()
    assert table[0].startswith("| model | dim | apical tension (Pa um) per tau | lateral stress (Pa) per tau |")
    assert table[2] == "| m, driven by forces | 2D | 4e+04 | 0 | the basal surface creased | 3.6e+04 | 0 | 0.090 |"
    assert table[3] == "| m, driven by forces | 2D | 3e+04 | 3000 | the flanks closed | 2.4e+04 | 2400 | 0.080 |"
    fig, caption = closure_map.figure_closure_map(study)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "apical tension (Pa um)" and ax.get_ylabel() == "lateral stress (Pa)"
    assert ax.get_xlim()[1] == pytest.approx(1.05 * 36000) and ax.get_ylim()[1] == pytest.approx(1.05 * 6000)
    assert "the paper's alpha = 4 point" not in [t.get_text() for t in fig.legends[0].get_texts()]
    assert "schedule" not in caption


def test_more_than_three_maps_wrap_into_rows(monkeypatch):
    """Four models: two rows of panels (three, then one), each panel a model's, long titles wrapped."""
    from dataclasses import replace

    from vfurrow_fenicsx.post.report import closure_map

    names = ["a", "b", "c", "d, a model whose name is longer than the panel it names is wide"]
    found = [replace(_ray(alpha, 1.0, 1.2), model=name) for name in names for alpha in (1.0, 2.0, 4.0)]
    monkeypatch.setattr(closure_map, "rays", lambda study: found)
    fig, _ = closure_map.figure_closure_map(type("Study", (), {"title": "four"})())
    panels = [ax for ax in fig.axes if ax.get_xlabel()]
    assert len(panels) == 4
    rows = sorted({round(ax.get_position().y0, 3) for ax in panels})
    assert len(rows) == 2 and sum(round(ax.get_position().y0, 3) == rows[0] for ax in panels) == 1
    assert panels[3].get_title() == "d, a model whose name is longer than the panel\nit names is wide"
    fig.canvas.draw()  # the tick labels exist once drawn: every panel with no panel below it has its own
    labelled = [any(t.get_visible() and t.get_text() for t in ax.get_xticklabels()) for ax in panels]
    assert labelled == [False, True, True, True]
