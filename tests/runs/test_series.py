"""solution.xdmf: every field on one grid per written step, read back by results and by ParaView."""

import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from conftest import COARSE_2D, COARSE_3D, scene
from vfurrow_fenicsx.results import read_solution
from vfurrow_fenicsx.runs.runner import run

ROOT = Path(__file__).parents[2]
CELL_FIELDS = {"region", "omega_ac", "omega_el", "von_mises", "sigma_circumferential", "det_Fe"}
NODE_FIELDS = {"displacement", "contact_status", "contact_gap", "contact_reaction"}


def _serial_run(tmp_path, base, *sets):
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("a serial run")
    result = run(scene(base, "vitelline.enabled=true", *sets), tmp_path / "run", MPI.COMM_SELF)
    assert result.ok
    return tmp_path / "run"


@pytest.mark.parametrize("base, nodes_per_cell", [(COARSE_3D, 8), (COARSE_2D, 4)])
def test_every_field_is_on_the_one_grid_of_each_step(tmp_path, base, nodes_per_cell):
    folder = _serial_run(tmp_path, base)
    domain = ET.parse(folder / "solution.xdmf").getroot().find("Domain")
    (series,) = domain.findall("Grid")  # no mesh grid beside the series: ParaView shows one block
    assert series.get("CollectionType") == "Temporal"
    grids = series.findall("Grid")
    times = [float(g.find("Time").get("Value")) for g in grids]
    assert times == pytest.approx([0.2, 0.4] if base is COARSE_3D else [0.2, 0.4, 0.6])
    for grid in grids:
        centres = {a.get("Name"): a.get("Center") for a in grid.findall("Attribute")}
        assert centres == {**dict.fromkeys(CELL_FIELDS, "Cell"), **dict.fromkeys(NODE_FIELDS, "Node")}
        assert grid.find("Topology").get("NodesPerElement") == str(nodes_per_cell)
    sol = read_solution(folder)
    assert set(sol.fields) == CELL_FIELDS | NODE_FIELDS
    assert sol.values("displacement", -1).shape == (len(sol.X), 3)  # 2D too: ParaView warps by 3-vectors
    region = sol.values("region", 0)
    assert region.shape == (len(sol.cells),) and set(np.unique(region)) <= {1.0, 2.0, 3.0, 4.0}
    assert np.all(sol.values("det_Fe", -1) > 0)


def test_a_series_written_by_dolfinx_is_still_read(tmp_path):
    """Folders written before (dolfinx's XDMFFile: a mesh grid and a series per field)."""
    from dolfinx import fem, io, mesh

    msh = mesh.create_unit_square(MPI.COMM_SELF, 2, 2, mesh.CellType.quadrilateral)
    u = fem.Function(fem.functionspace(msh, ("Lagrange", 1, (2,))), name="displacement")
    u.interpolate(lambda x: np.stack([x[0], 2 * x[1]]))
    region = fem.Function(fem.functionspace(msh, ("DG", 0)), name="region")
    region.x.array[:] = 2.0
    with io.XDMFFile(msh.comm, str(tmp_path / "solution.xdmf"), "w") as f:
        f.write_mesh(msh)
        for t in (0.5, 1.0):
            f.write_function(u, t)
            f.write_function(region, t)
    sol = read_solution(tmp_path)
    assert sol.times() == [0.5, 1.0] and sol.times("region") == [0.5, 1.0]
    assert np.allclose(sol.values("displacement", 1)[:, :2], sol.X[:, :2] * [1, 2])
    assert np.all(sol.values("region", 0) == 2.0)


@pytest.fixture(scope="module")
def pvpython():
    """(pvpython, its environment): with a display, or on an Xvfb server started here and waited
    for (``-displayfd`` prints its number once it accepts clients)."""
    if shutil.which("pvpython") is None:
        pytest.skip("pvpython not found: install Debian's paraview and xvfb (apt-get install paraview xvfb) to run "
                    "the ParaView recipe; .ci/run does")
    if os.environ.get("DISPLAY"):
        yield ["pvpython"], dict(os.environ)
        return
    if shutil.which("Xvfb") is None:
        pytest.skip("no DISPLAY and no Xvfb: install xvfb (apt-get install xvfb) to run the ParaView recipe")
    server = subprocess.Popen(["Xvfb", "-displayfd", "1", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, text=True)
    try:
        number = server.stdout.readline().strip()
        if not number:
            pytest.skip("Xvfb did not start")
        yield ["pvpython"], {**os.environ, "DISPLAY": f":{number}"}
    finally:
        server.terminate()
        server.wait(timeout=30)


def _run_pvpython(command, env, *args) -> subprocess.CompletedProcess:
    """pvpython on ``args``, tried again when ParaView cannot connect to the X server: on this VM
    about 2 runs in 6 abort with "bad X server connection" on a live Xvfb (measured, with and without
    pytest), an infrastructure failure that says nothing of the file."""
    for _ in range(4):
        done = subprocess.run([*command, *map(str, args)], capture_output=True, text=True, timeout=300, env=env,
                              stdin=subprocess.DEVNULL)
        if "bad X server connection" not in done.stderr:
            break
    return done


def _colours(png: Path) -> tuple[tuple[int, int], int, float]:
    """Size, number of distinct colours and the fraction of pixels that are not the background."""
    from PIL import Image

    image = np.asarray(Image.open(png).convert("RGB")).reshape(-1, 3)
    colours, counts = np.unique(image, axis=0, return_counts=True)
    return Image.open(png).size, len(colours), 1 - counts.max() / counts.sum()


def _script_regions() -> dict[int, tuple[str, tuple[float, float, float]]]:
    """The script's REGIONS table, read from its source (it runs under pvpython, not here)."""
    import ast

    tree = ast.parse((ROOT / "scripts/paraview_warp.py").read_text())
    (node,) = [n for n in tree.body if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "REGIONS"]
    return ast.literal_eval(node.value)


def test_the_paraview_recipe_names_the_regions_of_the_model():
    from vfurrow_fenicsx.model.geometry import ANTERIOR, CELL_REGIONS, POSTERIOR

    assert {tag: name for tag, (name, _) in _script_regions().items()} == {t: n for n, t in CELL_REGIONS.items()}
    source = (ROOT / "scripts/paraview_warp.py").read_text()
    assert f"ANTERIOR, POSTERIOR = {ANTERIOR}, {POSTERIOR}" in source


def _region_pixels(png: Path) -> dict[str, float]:
    """Region name -> the fraction of the image's pixels of its colour's hue (shaded: any brightness)."""
    import colorsys

    from PIL import Image

    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=float).reshape(-1, 3) / 255
    hsv = np.array([colorsys.rgb_to_hsv(*c) for c in np.unique(rgb, axis=0)])
    colours, counts = np.unique(rgb, axis=0, return_counts=True)
    out = {}
    for name, colour in _script_regions().values():
        hue, sat, _ = colorsys.rgb_to_hsv(*colour)
        near = (np.abs((hsv[:, 0] - hue + 0.5) % 1 - 0.5) < 0.03) & (hsv[:, 1] > 0.5 * sat)
        out[name] = counts[near].sum() / counts.sum()
    return out


@pytest.mark.slow
@pytest.mark.parametrize("base", [COARSE_3D, COARSE_2D])
def test_the_paraview_recipe_shows_the_whole_warped_embryo_coloured(tmp_path, base, pvpython):
    command, env = pvpython
    folder = _serial_run(tmp_path, base)
    prefix = tmp_path / "shot"
    done = _run_pvpython(command, env, ROOT / "scripts/paraview_warp.py", folder / "solution.xdmf", prefix,
                         "--size", "400", "300")
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert summary["dataset"] == "vtkUnstructuredGrid"  # one block
    assert summary["time"] == pytest.approx(0.4 if base is COARSE_3D else 0.6)
    assert CELL_FIELDS <= set(summary["arrays"]["CELLS"]) and NODE_FIELDS <= set(summary["arrays"]["POINTS"])
    X = read_solution(folder).X
    reference = np.ravel([[X[:, i].min(), X[:, i].max()] for i in range(3)])
    assert np.abs(np.array(summary["bounds"]) - reference).max() > 0.1  # the body shown is the warped one
    # the whole embryo, mirrored as run.json's body says: x (and in 3D z) both sides of 0
    record = json.loads((folder / "run.json").read_text())
    assert summary["symmetry"] == record["body"]["symmetry"] == ("quarter" if base is COARSE_3D else "half")
    assert summary["reflections"] == (["X", "Z"] if base is COARSE_3D else ["X"])
    whole = summary["whole_bounds"]
    assert whole[0] == pytest.approx(-whole[1]) and whole[0] < -80
    if base is COARSE_3D:
        assert whole[4] == pytest.approx(-whole[5]) and whole[4] < -240
        assert summary["section_z"] == pytest.approx(233 - 250)  # the reference's 233 um from the posterior pole
    names = ["region", "von_mises"] + (["region_section", "von_mises_section"] if base is COARSE_3D else [])
    assert summary["written"] == [f"{prefix}_{name}.png" for name in names]
    for name in names:
        size, colours, body = _colours(Path(f"{prefix}_{name}.png"))
        assert size == (400, 300)
        assert colours > 20, f"{name}: {colours} colours"  # the shaded body and the colour bar, not a blank view
        assert 0.05 < body < 0.9, f"{name}: the body covers {body:.0%} of the view"
    # categories: from the ventral side the mesoderm between the ectoderm, in 3D the two caps at the ends
    seen = {name: share for name, share in _region_pixels(Path(f"{prefix}_region.png")).items() if share > 0.005}
    expected = {"mesoderm", "ectoderm"} | ({"anterior", "posterior"} if base is COARSE_3D else set())
    assert set(seen) == expected, seen
    if base is COARSE_3D:  # the section: the ring of mesoderm and ectoderm, no cap
        seen = _region_pixels(Path(f"{prefix}_region_section.png"))
        assert seen["mesoderm"] > 0.005 and seen["ectoderm"] > 0.005, seen


def test_the_paraview_recipe_without_a_display_says_what_to_install(tmp_path):
    """No DISPLAY: an X-only ParaView (Debian's) is refused before the first render, which would
    die of SIGSEGV; an EGL or OSMesa build renders offscreen."""
    if shutil.which("pvpython") is None:
        pytest.skip("pvpython not found: install Debian's paraview (apt-get install paraview)")
    folder = _serial_run(tmp_path, COARSE_2D)
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    done = subprocess.run(["pvpython", ROOT / "scripts/paraview_warp.py", folder / "solution.xdmf", tmp_path / "shot"],
                          capture_output=True, text=True, timeout=300, env=env, stdin=subprocess.DEVNULL)
    assert done.returncode in (0, 2), done.stderr[-2000:]
    if done.returncode == 2:
        (line,) = done.stderr.strip().splitlines()
        assert "DISPLAY is not set" in line and "xvfb-run -a" in line and "apt-get install xvfb" in line
        assert not list(tmp_path.glob("shot*"))


@pytest.mark.slow
def test_the_paraview_recipe_refuses_a_series_of_blocks(tmp_path, pvpython):
    command, env = pvpython
    test_a_series_written_by_dolfinx_is_still_read(tmp_path)
    done = _run_pvpython(command, env, ROOT / "scripts/paraview_warp.py", tmp_path / "solution.xdmf",
                         tmp_path / "shot")
    assert done.returncode == 2
    assert "the reader gives a vtkMultiBlockDataSet, not one grid" in done.stderr
