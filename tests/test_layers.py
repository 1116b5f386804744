"""Which layers may import the solver's world (dolfinx, PETSc, MPI, gmsh, scipy, ...), checked over
the source, and reading and drawing real run and study folders in a process where those cannot be
imported at all (issue 23: results without the solver)."""

from __future__ import annotations

import ast
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import vfurrow_fenicsx
from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.results import read_run

PACKAGE = Path(vfurrow_fenicsx.__file__).resolve().parent
ROOT = PACKAGE.parent

# the solver's world: none of it is in the reading set (numpy, h5py, matplotlib, pyyaml, pydantic)
HEAVY = {"dolfinx", "dolfinx_solver", "petsc4py", "slepc4py", "mpi4py", "gmsh", "scipy", "ufl", "basix", "ffcx", "meshio"}
# what needs dolfinx_solver imported first (compiled against its MPI and PETSc): the gate, ``solver``
GATED = {"dolfinx", "petsc4py", "slepc4py", "basix", "ffcx", "gmsh"}

# the modules that may import HEAVY packages (anywhere in the module), by layer; every other
# module of the package reads and draws with the reading set alone
MAY_IMPORT_HEAVY = {
    "package": {""},  # check_dolfinx: dolfinx_solver, then dolfinx, when the gate (solver/__init__) calls it
    "solver": {"solver.bordered", "solver.branching", "solver.nullspace", "solver.reduction"},
    "model": {"model.activation", "model.active", "model.body", "model.contact", "model.crossings", "model.export",
              "model.forces",
              "model.material", "model.meshing", "model.pressure", "model.probes", "model.rotation_hold",
              "model.self_contact", "model.simulation", "model.tension", "model.yolk"},
    "runs": {"runs.checkpoint", "runs.interrupts", "runs.lock", "runs.memory", "runs.observables", "runs.output",
             "runs.runner", "runs.sensitivity", "runs.series"},
    "study": {"study.runner"},
    "fitting": {"fitting.runner"},
    "logs": {"logs"},  # mpi4py, where it is installed (world_rank: 0 without it)
}
# where the command line and the library start reading (the parser itself imports model.export)
READERS = ["results", "post", "post.plots", "post.report", "study.file", "study.folder", "fitting.file", "api", "cli",
           "model.export"]


def _modules() -> dict[str, ast.Module]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        name = ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
        out[name.removesuffix(".__init__").removesuffix("__init__")] = ast.parse(path.read_text(), str(path))
    return out


def _ours(module: str, node: ast.ImportFrom) -> list[str]:
    """The package-relative names (``model.sections``, ``solver``) a relative import may refer to:
    the module it names and each imported name as a submodule of it."""
    base = module.split(".") if module else []
    base = base if _is_package(module) else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    target = ".".join([*base, *([node.module] if node.module else [])])
    return [target, *(".".join(filter(None, [target, a.name])) for a in node.names)]


def _imports(module: str, tree: ast.Module):
    """(top-level?, third-party root or None, our module or None, line) for every import in the
    module; an import inside a function is not top-level (it runs when called), and those under
    ``if TYPE_CHECKING:`` are left out (they never run)."""
    def walk(node, top):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue
            if isinstance(child, ast.Import):
                yield from ((top, a.name.split(".")[0], None, child.lineno) for a in child.names)
            elif isinstance(child, ast.ImportFrom) and child.level:
                yield from ((top, None, ours, child.lineno) for ours in _ours(module, child))
            elif isinstance(child, ast.ImportFrom):
                yield top, (child.module or "").split(".")[0], None, child.lineno
            else:
                yield from walk(child, top and not isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda))
    yield from walk(tree, True)


def _is_package(name: str) -> bool:
    return (PACKAGE / name.replace(".", "/") / "__init__.py").is_file() or name == ""


def test_only_the_solver_side_imports_the_solver_world():
    importers = {name for name, tree in _modules().items()
                 if any(root in HEAVY for _, root, _, _ in _imports(name, tree))}
    allowed = set().union(*MAY_IMPORT_HEAVY.values())
    assert importers == allowed, (f"imports the solver's world but is not listed: {sorted(importers - allowed)}; "
                                  f"listed but imports none of it: {sorted(allowed - importers)}")


def test_the_readers_import_nothing_of_the_solver_on_import():
    """The module-level imports reachable from where reading starts bring in no HEAVY package and
    never the gate (``solver``): functions that run the solver may import it, imports may not."""
    modules = _modules()
    seen, todo = set(), list(READERS)
    while todo:
        name = todo.pop()
        if name in seen or name not in modules:
            continue
        seen.add(name)
        for top, root, ours, line in _imports(name, modules[name]):
            if not top:
                continue
            assert root not in HEAVY, f"{name}:{line} imports {root} on import; the readers reach {name}"
            if ours is not None:
                assert ours.split(".")[0] != "solver", f"{name}:{line} imports the solver on import"
                parts = ours.split(".")
                todo += [".".join(parts[:k]) for k in range(1, len(parts) + 1)]
    assert {"results", "runs.files", "runs.columns", "model.sections", "model.geometry", "config"} <= seen


def test_the_gate_comes_first():
    """A module outside solver/ that imports dolfinx, PETSc, basix, FFCx or gmsh imports the gate
    (``solver``: dolfinx_solver ahead of dolfinx) at its top before them, or, for imports inside a
    function only, in that function before them."""
    for name, tree in _modules().items():
        if name.split(".")[0] == "solver" or name == "":
            continue
        imports = list(_imports(name, tree))
        gates = [(top, line) for top, _, ours, line in imports if ours == "solver" or (ours or "").startswith("solver.")]
        for top, root, _, line in imports:
            if root not in GATED:
                continue
            module_gate = [g for t, g in gates if t]
            if top:
                assert module_gate and min(module_gate) < line, f"{name}:{line} imports {root} before the gate"
            else:
                assert module_gate or any(g < line for t, g in gates if not t), f"{name}:{line}: {root} without the gate"


# --------------------------------------------------------------------------- without the solver
BLOCKER = f"""
import sys

BLOCKED = {sorted(HEAVY)!r}


class ReadingOnly:
    \"\"\"A reading-only install: the solver's world cannot be imported.\"\"\"

    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked: reading only)", name=name)
        return None


sys.meta_path.insert(0, ReadingOnly())
"""

READ = """
import csv, json, sys
from pathlib import Path

import vfurrow_fenicsx as vf
from vfurrow_fenicsx.post.plots import plot_run
from vfurrow_fenicsx.post.report import write_report
from vfurrow_fenicsx.study.folder import summary_rows

run2d, run3d, study_folder, out = (Path(a) for a in sys.argv[1:5])
assert Path(vf.__file__).resolve().parent == Path(sys.argv[5]), vf.__file__
found = {}
for name, folder in (("2d", run2d), ("3d", run3d)):
    run = vf.read_run(folder)
    section = run.section("apical")
    found[name] = {"rows": len(run.observables["tau"]), "status": run.status, "section": section.x.tolist(),
                   "times": len(run.solution.times()), "h": run.observables["h"].tolist()}
study = vf.load_study(study_folder / "study.yaml")
result = vf.StudyResult(0, study, study_folder)
columns, rows = summary_rows(study, study_folder)  # the summary rebuilt from the case folders
found["study"] = {"summary": result.summary(), "rebuilt": rows, "runs": sorted(result.runs())}
found["plots"] = sorted(p.name for p in plot_run(run3d, out / "plot3d_"))
found["report"] = sorted(p.name for p in write_report([study_folder, run3d], out / "report"))
found["loaded"] = sorted(m for m in sys.modules if m.split(".")[0] in {blocked})
print(json.dumps(found))
"""


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> dict[str, Path]:
    """Real folders made with the solver: a 2D run, a 3D run and a study of two 2D cases."""
    from mpi4py import MPI

    from vfurrow_fenicsx import api
    from vfurrow_fenicsx.runs.runner import run

    root = tmp_path_factory.mktemp("layers")
    out = {"2d": root / "run2d", "3d": root / "run3d", "study": root / "study"}
    assert run(scene(COARSE_2D, "vitelline.enabled=true"), out["2d"], MPI.COMM_WORLD).ok
    assert run(scene(COARSE_3D), out["3d"], MPI.COMM_WORLD).ok
    study_file = root / "tiny.yaml"
    study_file.write_text(yaml.safe_dump({"name": "tiny_layers", "scene": {}, "set": COARSE_2D,
                                          "sweep": {"active.alpha": [4, 8]}}))
    assert api.run_study(study_file, out["study"]).ok
    return out


def _blocked(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    """``python ARGS`` with the solver's world blocked (a sitecustomize on PYTHONPATH) and this
    checkout's package first on the path."""
    site = tmp_path / "reading_only"
    site.mkdir(exist_ok=True)
    (site / "sitecustomize.py").write_text(BLOCKER)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)


@pytest.mark.slow
def test_reading_and_drawing_without_the_solver(folders, tmp_path):
    child = _blocked(tmp_path, "-c", READ.replace("{blocked}", repr(HEAVY)),
                     *(str(folders[k]) for k in ("2d", "3d", "study")), str(tmp_path), str(PACKAGE))
    assert child.returncode == 0, child.stderr
    found = json.loads(child.stdout.strip().splitlines()[-1])
    assert found["loaded"] == []
    for name in ("2d", "3d"):  # what the process with the solver reads from the same folder
        here = read_run(folders[name])
        assert found[name]["status"] == "completed" and found[name]["rows"] == len(here.observables["tau"]) >= 2
        assert found[name]["times"] == len(here.solution.times()) and found[name]["h"] == here.observables["h"].tolist()
        assert np.array_equal(found[name]["section"], here.section("apical").x) and len(found[name]["section"]) > 3
    with open(folders["study"] / "summary.csv", newline="") as f:
        written = list(csv.DictReader(f))
    assert found["study"]["summary"] == written and len(written) == 2
    assert [r["status"] for r in found["study"]["rebuilt"]] == ["completed", "completed"]
    assert [r["h"] for r in found["study"]["rebuilt"]] == [r["h"] for r in written]
    assert len(found["study"]["runs"]) == 2
    assert {"plot3d_observables.png", "plot3d_section.png", "plot3d_yolk_sections.png"} <= set(found["plots"])
    assert "report.md" in found["report"] and "alpha.png" in found["report"] and "embryo_3d.png" in found["report"]


@pytest.mark.slow
def test_the_commands_plot_and_report_without_the_solver(folders, tmp_path):
    plot = _blocked(tmp_path, "-m", "vfurrow_fenicsx", "plot", str(folders["2d"]), "--output", str(tmp_path / "p_"))
    assert plot.returncode == 0, plot.stderr
    assert "wrote" in plot.stdout and (tmp_path / "p_section.png").is_file()
    report = _blocked(tmp_path, "-m", "vfurrow_fenicsx", "report", str(folders["study"]), "--output", str(tmp_path / "r"))
    assert report.returncode == 0, report.stderr
    assert (tmp_path / "r" / "report.md").is_file() and (tmp_path / "r" / "alpha.png").is_file()
    listed = _blocked(tmp_path, "-m", "vfurrow_fenicsx", "study", str(folders["study"] / "study.yaml"), "--list")
    assert listed.returncode == 0 and len(listed.stdout.splitlines()) == 2, listed.stderr
    # a command that runs the solver says, in one line, that this install has none
    ran = _blocked(tmp_path, "-m", "vfurrow_fenicsx", "run", str(ROOT / "configs" / "smoke.yaml"), "--output", "x")
    assert ran.returncode == 2 and "needs the solver" in ran.stderr and "Traceback" not in ran.stderr, ran.stderr


def _lines(text: str) -> dict[str, str]:
    return dict(line.split(": ", 1) for line in text.splitlines() if ": " in line)


def test_version_says_whether_the_solver_is_installed(tmp_path):
    """``version`` in a reading-only install: this package's and the reading set's versions and
    one line saying the solver is not installed, exit 0; with the solver, its versions."""
    import dolfinx
    import mpi4py
    import petsc4py

    reading = _blocked(tmp_path, "-m", "vfurrow_fenicsx", "version")
    assert reading.returncode == 0 and reading.stderr == "", reading.stderr
    said = _lines(reading.stdout)
    assert said["vfurrow_fenicsx"] == vfurrow_fenicsx.__version__ and said["numpy"] == np.__version__
    assert {"python", "h5py", "matplotlib", "pyyaml", "pydantic"} <= set(said)
    assert said["solver"].startswith("not installed (dolfinx, petsc4py, mpi4py: ") and "make install" in said["solver"]
    assert not {"dolfinx", "petsc", "petsc4py", "mpi", "mpi4py", "gmsh", "scipy"} & set(said)

    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    full = subprocess.run([sys.executable, "-m", "vfurrow_fenicsx", "version"], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=600)
    assert full.returncode == 0, full.stderr
    said = _lines(full.stdout)
    assert said["vfurrow_fenicsx"] == vfurrow_fenicsx.__version__ and "solver" not in said
    assert (said["dolfinx"], said["petsc4py"], said["mpi4py"]) == (dolfinx.__version__, petsc4py.__version__,
                                                                  mpi4py.__version__)


NO_SCIPY_PACKAGES = """
import sys


class NoScipyPackages:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[:2] in (["scipy", "sparse"], ["scipy", "spatial"], ["scipy", "interpolate"]):
            raise ModuleNotFoundError(f"No module named {name!r} (blocked)", name=name)
        return None


sys.meta_path.insert(0, NoScipyPackages())
"""


@pytest.mark.slow
def test_a_2d_run_of_a_cached_mesh_imports_none_of_scipys_packages(tmp_path):
    """scipy's sparse, spatial and interpolate packages are imported where a scene needs them (a
    mesh generated, the 3D B-spline membrane, self-contact's search), not by every run: a 2D run
    with the membrane, on a mesh already cached, runs with them blocked (bench/README.md section 12)."""
    (tmp_path / "ring.yaml").write_text("vitelline:\n  enabled: true\n")
    args = ["-m", "vfurrow_fenicsx", "run", "ring.yaml", "-q",
            *(a for kv in COARSE_2D for a in ("--set", kv))]
    env = {**os.environ, "VFURROW_MESH_CACHE": str(tmp_path / "cache"),
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    made = subprocess.run([sys.executable, *args, "--output", "made"], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=600)
    assert made.returncode == 0, made.stderr  # the mesh generated (scipy's sparse graph and k-d tree) and cached
    site = tmp_path / "no_scipy_packages"
    site.mkdir()
    (site / "sitecustomize.py").write_text(NO_SCIPY_PACKAGES)
    env["PYTHONPATH"] = os.pathsep.join([str(site), env["PYTHONPATH"]])
    ran = subprocess.run([sys.executable, *args, "--output", "cached"], capture_output=True, text=True, env=env,
                         cwd=tmp_path, timeout=600)
    assert ran.returncode == 0, ran.stderr
    assert read_run(tmp_path / "cached").observables["h"].tolist() == read_run(tmp_path / "made").observables["h"].tolist()
