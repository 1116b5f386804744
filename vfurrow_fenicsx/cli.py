"""Command line: ``python -m vfurrow_fenicsx {run,mesh,check,study,sensitivity,fit,plot,report,version,schema-doc}``.

``run --resume DIR [--set load.KEY=VALUE ...]`` goes on with an interrupted or failed run
(``api.resume``); any other key is bad input. ``sensitivity RUN_FOLDER [--keys ...] [--step N]``
writes the run's ``sensitivities.csv`` (``api.sensitivity``); a folder without a checkpoint, or a
key that cannot be differentiated, is bad input. ``fit FIT [--output DIR] [--resume]`` fits a
scene's parameters to a target (``api.fit``): 0 when it converged, 1 when it spent its runs first,
2 for a bad fit file.

Owns argument parsing and turning results into exit codes, whose values ``runs.runner``
defines with the statuses (``EXIT_STATUS``, ``EXIT_INPUT``, ``study_exit_status``; the table in
docs/guide/running.md, "Statuses and exit codes"): 0 completed, 3 stopped at a located limit of the model
(the reason said as a warning), 1 a run that failed (the solver, a broken invariant, or an
internal error; its results up to the last converged step are kept), 2 bad
input (one message naming the key, never a traceback; ``runs.runner.INPUT_ERRORS``; a
folder another process writes into, or one holding another scene's completed run without
``--overwrite``), 128 + N a run or study ended by signal N (SIGTERM, SIGINT, SIGHUP;
``runs.interrupts``). Every
command is a call of the library (``api``) or of ``post``; the console logging is ``logs``'.
Works the same under ``mpirun -n N``: every rank computes the same messages and only rank 0
shows them. The solver (dolfinx, PETSc, MPI, gmsh) is imported only by the commands that need
it (``run``, ``mesh``, ``study`` but ``--list``, ``sensitivity``, ``fit``); ``plot``, ``report``, ``check``
and ``schema-doc`` work with the reading set alone, ``version`` says which of the two an install
has, and a command that needs a solver the install lacks exits 2 with one line saying so. A study shows one line per case on the
console (``-q`` none, ``-v`` everything); each case's run.log keeps its full log at any
verbosity.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from .config import ConfigError, schema_markdown
from .logs import setup_logging, world_rank
from .runs.columns import SENSITIVE_OBSERVABLES


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.exit(2, f"error: {message}\n")


logger = logging.getLogger("vfurrow_fenicsx")
STRICT_HELP = "PETSc options that PETSc does not read (misspelt) are an error (exit status 2), not a warning"


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m vfurrow_fenicsx", description="Ventral furrow invagination (FEniCSx).")
    talk = argparse.ArgumentParser(add_help=False)
    group = talk.add_mutually_exclusive_group()
    group.add_argument("-v", "--verbose", dest="verbosity", action="store_const", const=1, default=0,
                       help="also log every Newton iteration")
    group.add_argument("-q", "--quiet", dest="verbosity", action="store_const", const=-1,
                       help="log only warnings and errors")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, helptext in (("run", "run a scene"), ("mesh", "write only the tagged mesh (XDMF, or --format)"),
                           ("check", "validate and print the resolved scene")):
        s = sub.add_parser(name, help=helptext, parents=[talk])
        s.add_argument("config", nargs="?" if name == "run" else None, help="YAML scene file")
        s.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="override a scene key (dotted, e.g. active.alpha=6); repeatable"
                       + ("; with --resume only load.* keys" if name == "run" else ""))
        if name == "run":
            s.add_argument("--resume", metavar="DIR",
                           help="go on with the run in DIR from its last converged step (checkpoint.h5), in DIR")
            s.add_argument("--overwrite", action="store_true",
                           help="replace a completed or stopped run of another resolved scene (another value of a key that "
                                "changes results) in the output folder")
            s.add_argument("--strict", action="store_true", help=STRICT_HELP)
        if name != "check":
            s.add_argument("--output", help="output folder (default: output.dir of the scene)")
        if name == "mesh":
            from .model.export import FORMATS, FormatsAction

            s.add_argument("--format", dest="formats", action=FormatsAction, default=["xdmf"], metavar="LIST",
                           help=f"comma-separated, from {', '.join(FORMATS)} (default xdmf: mesh.xdmf via dolfinx)")
    s = sub.add_parser("study", help="run the cases of a study file (a sweep over scene keys)", parents=[talk])
    s.add_argument("study", help="YAML study file")
    s.add_argument("--jobs", type=int, metavar="N", help="run N cases side by side, each as its own process")
    s.add_argument("--resume", action="store_true",
                   help="skip completed and stopped cases; resume interrupted ones from their checkpoints; "
                        "rerun failed and missing ones")
    s.add_argument("--list", action="store_true", help="print the cases (id and overrides), one per line")
    s.add_argument("--case", metavar="K", help="run only case K (index or id) in this process, then update summary.csv")
    s.add_argument("--output", metavar="DIR", help="study folder (default: results/<study name>)")
    s.add_argument("--strict", action="store_true", help=STRICT_HELP)
    s = sub.add_parser("sensitivity", parents=[talk],
                       help="dJ/dp of a finished run's observables by one adjoint solve each -> RUN_FOLDER/sensitivities.csv")
    s.add_argument("folder", metavar="RUN_FOLDER", help="output folder of a run (its run.json and checkpoint.h5)")
    s.add_argument("--keys", nargs="+", metavar="KEY",
                   help="scene keys to differentiate by (default: every continuous key that enters the scene's forms; "
                        "a geometry.* key by a difference of two full runs)")
    s.add_argument("--observables", nargs="+", metavar="NAME",
                   help=f"{', '.join(SENSITIVE_OBSERVABLES)}, closure_tau, or a 3D section's depth h_<s> "
                        "(default: h, g, h_over_g, yolk_pressure; closure_tau where the run closed)")
    s.add_argument("--step", type=int, metavar="N",
                   help="the converged step (observables.csv's step; default the last, the checkpoint's; an earlier "
                        "one is stepped to again)")
    s = sub.add_parser("fit", parents=[talk],
                       help="fit scene parameters to target observables (least squares, adjoint Jacobian; or the least of an "
                            "observable that meets them, minimise) -> DIR/fit.csv, "
                            "fit.json, runs/")
    s.add_argument("fit", metavar="FIT", help="YAML fit file: a scene, parameters with bounds, a target")
    s.add_argument("--output", metavar="DIR", help="fit folder (default: results/<fit name>)")
    s.add_argument("--resume", action="store_true",
                   help="read back the finished forward runs of the same parameter values instead of running them again")
    s = sub.add_parser("plot", help="draw PNG figures of a results folder", parents=[talk])
    s.add_argument("results", help="output folder of a run")
    s.add_argument("--output", metavar="FILE_PREFIX", help="path prefix of the PNGs (default: RESULTS/plots/)")
    s = sub.add_parser("report", help="the paper's figures and report.md of studies or runs", parents=[talk])
    s.add_argument("folders", nargs="+", metavar="DIR",
                   help="study folder (summary.csv) or run folder; several are merged (e.g. a 3D and a 2D study)")
    s.add_argument("--output", metavar="OUT", help="report folder (default: the first DIR/report)")
    s.add_argument("--case", metavar="ID", help="the case of the per-case figures (default: the closest to the reference)")
    sub.add_parser("version", help="print versions", parents=[talk])
    sub.add_parser("schema-doc", help="print the scene reference (docs/config.md)", parents=[talk])
    return p


def _plot(results: str, output: str | None) -> int:
    from .post.plots import plot_run
    from .results import ResultsError

    try:
        paths = plot_run(results, output)
    except ResultsError as err:  # raised alike on every rank; said once
        logger.error("%s", err)
        return 2
    for path in paths:
        logger.info("wrote %s", path)
    return 0


def _report(folders: list[str], output: str | None, case: str | None) -> int:
    from .post.report import ReportError, write_report

    try:
        paths = write_report(folders, output, case)
    except ReportError as err:  # raised alike on every rank; said once
        logger.error("%s", err)
        return 2
    if paths:
        logger.info("wrote %s and %d figure files in %s", paths[-1].name, len(paths) - 1, paths[-1].parent)
    return 0


def _solver_missing(args) -> str:
    """'' when the command needs no solver (plot, report, check, schema-doc, version, study --list) or
    the solver layer imports (dolfinx_solver ahead of dolfinx, its version checked), else the
    message saying why it does not (dolfinx, PETSc, MPI or gmsh missing, or a dolfinx too old)."""
    if args.command in ("plot", "report", "check", "schema-doc", "version") or (args.command == "study" and args.list):
        return ""
    try:
        from . import solver  # noqa: F401 - the gate to dolfinx
    except ImportError as err:
        return f"{args.command}: this needs the solver, which does not import here ({err}); {INSTALL_SOLVER}"
    return ""


INSTALL_SOLVER = "install it with 'make install', or pip install 'vfurrow_fenicsx[solver]'"


def _version() -> int:
    """``version``: every package's version where the solver imports; else the reading set's and
    one line saying the solver is not installed (exit 0 both ways: a reading-only install is one)."""
    from . import reading_versions

    try:
        from . import solver  # noqa: F401 - the gate to dolfinx
    except ImportError as err:
        found = {**reading_versions(),
                 "solver": f"not installed (dolfinx, petsc4py, mpi4py: {err}); run, mesh and study need it: "
                           f"{INSTALL_SOLVER}"}
    else:
        from .runs.output import versions

        found = versions()
    _stdout("".join(f"{k}: {v}\n" for k, v in found.items()))
    return 0


def _set_without_value(argv: list[str]) -> str:
    """The message for ``--set KEY VALUE`` (two words, which argparse reports as an unrecognised
    VALUE), or '' when every --set has its KEY=VALUE."""
    for k, word in enumerate(argv[:-1]):
        if word == "--set" and "=" not in argv[k + 1]:
            key, value = argv[k + 1], argv[k + 2] if k + 2 < len(argv) and not argv[k + 2].startswith("-") else "VALUE"
            return f"error: --set {key}: give KEY=VALUE as one word, e.g. --set {key}={value}\n"
    return ""


def main(argv: list[str] | None = None) -> int:
    hint = _set_without_value(sys.argv[1:] if argv is None else list(argv))
    if hint:
        sys.stderr.write(hint)
        return 2
    args = _parser().parse_args(argv)
    setup_logging(args.verbosity, {"study": "vfurrow_fenicsx.study", "fit": "vfurrow_fenicsx.fitting"}.get(args.command))
    missing = _solver_missing(args)
    if missing:
        _error(missing)
        return 2
    if args.command == "study":
        return _study(args)
    if args.command == "plot":
        return _plot(args.results, args.output)
    if args.command == "report":
        return _report(args.folders, args.output, args.case)
    if args.command == "version":
        return _version()
    if args.command == "schema-doc":
        sys.stdout.write(schema_markdown())
        return 0
    if args.command == "sensitivity":
        return _sensitivity(args)
    if args.command == "fit":
        return _fit(args)
    if args.command == "run" and (args.resume is None) == (args.config is None):
        _error("run: give a scene file or --resume DIR (not both)")
        return 2
    if args.command == "run" and args.resume is not None:
        if args.output:
            _error("run --resume: the run goes on in DIR; --output does not apply")
            return 2
        return _resume(args.resume, args.overrides, args.strict)
    from . import api

    try:
        scene = api.load_scene(args.config, args.overrides)
    except ConfigError as err:
        _error(err)
        return 2
    if args.command == "check":
        import yaml

        _stdout(yaml.safe_dump(scene.to_dict(), sort_keys=False))
        return 0
    folder = Path(args.output or scene.output.dir)
    if args.command == "mesh":
        return _exit_status(lambda: _mesh(scene, folder, args.formats))
    return _exit_status(lambda: api.run(scene, folder, overwrite=args.overwrite, strict=args.strict))


def _mesh(scene, folder: Path, formats: list[str]) -> None:
    from .model.export import write_mesh

    for path in write_mesh(scene, folder, formats):
        logger.info("mesh written to %s", path)


def _exit_status(call) -> int:
    """The run's exit status (``RunResult.exit_status``: 0 completed, 3 stopped, 1 failed, 128 + N
    interrupted by signal N), 0 for a command without a RunResult (``call`` returns None), or 2
    for input the mesher or PETSc refuses (ResumeError is a ConfigError)."""
    from .runs.runner import EXIT_INPUT, INPUT_ERRORS

    try:
        result = call()
    except INPUT_ERRORS as err:  # the input, not a failed run
        _error(err)
        return EXIT_INPUT
    if result is None:
        return 0
    if result.stopped:  # the model's limit, not an error: one warning line with the reason
        logger.warning("stopped: %s", result.reason)
    elif not result.ok:
        _error(result.reason)
    return result.exit_status


def _resume(folder: str, overrides: list[str], strict: bool) -> int:
    from . import api

    return _exit_status(lambda: api.resume(folder, overrides, strict=strict))


def _sensitivity(args) -> int:
    from . import api

    def call() -> None:
        result = api.sensitivity(args.folder, args.keys, args.step, args.observables)
        logger.info("wrote %s (step %d, tau %.6g: %d rows)", result.path, result.step, result.tau, len(result.rows))

    return _exit_status(call)


def _fit(args) -> int:
    from . import api
    from .fitting.runner import FitInterrupted

    try:
        result = api.fit(args.fit, args.output, resume=args.resume)
    except api.INPUT_ERRORS as err:  # a ConfigError (the fit file, a FitError) among them
        _error(err)
        return 2
    except FitInterrupted as err:
        _error(f"{err}; run the fit again with --resume to go on")
        return 128 + (err.signal or 2)
    if not result.ok:
        _error(f"fit {result.status}: {result.message} (the best values so far in {result.folder}/fit.json)")
    return result.exit_status


def _study(args) -> int:
    from . import api

    try:
        study = api.load_study(args.study)
        if args.list:
            _stdout("".join(f"{c.id}\t{' '.join(c.assignments)}".rstrip() + "\n" for c in study.cases))
            return 0
        return api.run_study(study, args.output, args.jobs, args.resume, args.case, args.strict).status
    except ConfigError as err:  # first: --list needs no runner, whose INPUT_ERRORS import the solver
        _error(err)
        return 2
    except api.INPUT_ERRORS as err:
        _error(err)
        return 2
    except KeyboardInterrupt:
        _error("interrupted; run again with --resume to go on")
        return 130


def _error(message) -> None:
    logger.error("%s", message)


def _stdout(text: str) -> None:
    """A command's result (not a log message): written once, by rank 0."""
    if world_rank() == 0:
        sys.stdout.write(text)
        sys.stdout.flush()
