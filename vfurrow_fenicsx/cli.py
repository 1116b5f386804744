"""Command line: ``python -m vfurrow_fenicsx {run,mesh,check,plot,version,schema-doc}``.

Owns argument parsing and exit codes: 0 success, 1 a run that failed (solver or model
limit; its results up to the last converged step are kept), 2 bad input (one message
naming the key, never a traceback). Works the same under ``mpirun -n N``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .config import ConfigError, load_scene, schema_markdown


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.exit(2, f"error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m vfurrow_fenicsx", description="Ventral furrow invagination (FEniCSx).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, helptext in (("run", "run a scene"), ("mesh", "write only the tagged mesh (XDMF)"),
                           ("check", "validate and print the resolved scene")):
        s = sub.add_parser(name, help=helptext)
        s.add_argument("config", help="YAML scene file")
        s.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="override a scene key (dotted, e.g. active.alpha=6); repeatable")
        if name != "check":
            s.add_argument("--output", help="output folder (default: output.dir of the scene)")
    s = sub.add_parser("plot", help="draw PNG figures of a results folder")
    s.add_argument("results", help="output folder of a run")
    s.add_argument("--output", metavar="FILE_PREFIX", help="path prefix of the PNGs (default: RESULTS/plots/)")
    sub.add_parser("version", help="print versions")
    sub.add_parser("schema-doc", help="print the scene reference (docs/config.md)")
    return p


def _print0(msg: str) -> None:
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        print(msg, flush=True)


def _write_mesh(scene, folder: Path) -> Path:
    from dolfinx import io
    from mpi4py import MPI

    from .geometry import load_body

    body = load_body(scene.geometry, scene.mesh, MPI.COMM_WORLD)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "mesh.xdmf"
    body.mesh.topology.create_connectivity(body.mesh.topology.dim - 1, body.mesh.topology.dim)
    with io.XDMFFile(MPI.COMM_WORLD, str(path), "w") as f:
        f.write_mesh(body.mesh)
        body.cell_tags.name = "regions"
        body.facet_tags.name = "surfaces"
        f.write_meshtags(body.cell_tags, body.mesh.geometry)
        f.write_meshtags(body.facet_tags, body.mesh.geometry)
    return path


def _plot(results: str, output: str | None) -> int:
    from .plots import PlotError, plot_run

    try:
        paths = plot_run(results, output, log=_print0)
    except PlotError as err:  # raised alike on every rank; said once
        from mpi4py import MPI

        if MPI.COMM_WORLD.rank == 0:
            print(f"error: {err}", file=sys.stderr)
        return 2
    for path in paths:
        _print0(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "plot":
        return _plot(args.results, args.output)
    if args.command == "version":
        from .output import versions

        for k, v in versions().items():
            _print0(f"{k}: {v}")
        return 0
    if args.command == "schema-doc":
        sys.stdout.write(schema_markdown())
        return 0
    try:
        scene = load_scene(args.config, args.overrides)
    except ConfigError as err:
        _error(err)
        return 2
    if args.command == "check":
        import yaml

        _print0(yaml.safe_dump(scene.to_dict(), sort_keys=False))
        return 0
    from .geometry import MeshGenerationError
    from .simulation import run
    from .solver import SolverOptionsError

    folder = Path(args.output or scene.output.dir)
    try:
        if args.command == "mesh":
            _print0(f"mesh written to {_write_mesh(scene, folder)}")
            return 0
        result = run(scene, folder)
    except (SolverOptionsError, MeshGenerationError) as err:  # the scene's input, not a failed run
        _error(err)
        return 2
    if not result.ok:
        _error(result.reason)
        return 1
    return 0


def _error(message) -> None:
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        print(f"error: {message}", file=sys.stderr, flush=True)
