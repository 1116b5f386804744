"""scripts/force_strains.py: the paper's active strains read off a run's deformed cells. Zero in
the reference state; a strain-driven ring realises about what it imposes; an apical tension
alone makes the mesoderm's cells constrict apically and elongate."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.runs.runner import run

ROOT = Path(__file__).resolve().parents[2]
COARSE = ["preset=paper", "mesh.size=12", "load.steps=3"]


def _script():
    spec = importlib.util.spec_from_file_location("force_strains", ROOT / "scripts/force_strains.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    out = {}
    for name, config, tau in (("strains", "cross_section_2d.yaml", 1.2), ("forces", "force_2d.yaml", 0.6)):
        folder = tmp_path_factory.mktemp(name)
        res = run(load_scene(ROOT / "configs" / config, [*COARSE, f"load.tau_end={tau}"]), folder, MPI.COMM_SELF)
        assert res.ok, res.reason
        out[name] = folder
    return out


def test_the_reference_state_has_no_strain(folders):
    theta, w_ac, w_el = _script().cell_strains(folders["strains"], None)
    assert theta.min() < 5 and theta.max() > 175  # the half ring, cell by cell
    assert np.abs(w_ac).max() < 1e-12 and np.abs(w_el).max() < 1e-12


def test_a_strain_driven_ring_realises_about_what_it_imposes(folders):
    tau, h, imposed_ac, imposed_el, mid_ac, mid_el, mean_ac, mean_el = _script().summary(folders["strains"])[-1]
    assert tau == pytest.approx(1.2) and imposed_ac == pytest.approx(0.72) and imposed_el == pytest.approx(0.18)
    assert 0.6 * imposed_ac < mid_ac < imposed_ac  # the elastic strain takes part of the wedge
    assert 0.6 * imposed_el < mid_el < 1.8 * imposed_el


def test_an_apical_tension_alone_constricts_and_elongates_the_mesoderm(folders):
    rows = _script().summary(folders["forces"])
    assert all(r[2] == 0 and r[3] == 0 for r in rows)  # nothing imposed
    mid_ac, mid_el = np.array([r[4] for r in rows]), np.array([r[5] for r in rows])
    assert np.all(np.diff(mid_ac) > 0) and np.all(np.diff(mid_el) > 0) and mid_ac[-1] > 0.3 and mid_el[-1] > 0.08
