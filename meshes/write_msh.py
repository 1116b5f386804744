"""Write a scene's tagged mesh as a Gmsh file for inspection in the Gmsh GUI.

    .venv/bin/python meshes/write_msh.py configs/alpha4_no_vitelline.yaml [--set mesh.size=8] [-o shell.msh]

The mesh is the one a run uses: the structured shell (3D, O-grid pole caps) or ring (2D)
of ``vfurrow_fenicsx.meshing``, with physical groups mesoderm, ectoderm, anterior,
posterior (cells) and apical, basal, symmetry_x, symmetry_z (facets). Runs keep their
meshes in meshes/cache/ (keyed by the geometry and mesh parameters).
"""

import argparse
from pathlib import Path

from vfurrow_fenicsx.config import load_scene
from vfurrow_fenicsx.model.meshing import build_arrays, write_msh

if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("config")
    p.add_argument("--set", dest="overrides", action="append", default=[])
    p.add_argument("-o", "--output", default=None)
    a = p.parse_args()
    scene = load_scene(a.config, a.overrides)
    out = Path(a.output or f"{Path(a.config).stem}.msh")
    arrays = build_arrays(scene.geometry, scene.mesh)
    write_msh(arrays, out)
    print(f"{out}: {len(arrays.nodes)} nodes, {len(arrays.cells)} cells, {len(arrays.facets)} tagged facets")
