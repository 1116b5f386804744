"""vfurrow_fenicsx: a FEniCSx model of ventral furrow invagination in the Drosophila embryo.

The library (``api``) is reachable from the package itself: ``vfurrow_fenicsx.load_scene``,
``run``, ``resume``, ``read_run``, ``load_study``, ``run_study``, ``sensitivity``, ``load_fit`` and ``fit``
(imported on first use).

Importing the package imports no dolfinx, PETSc, MPI, gmsh or scipy: a finished run or study
is read and drawn (``results``, ``study``'s reading side, ``post``, the commands ``plot`` and
``report``) with numpy, h5py, matplotlib, pyyaml and pydantic alone. The solver layer
(``solver``, which everything that imports dolfinx imports first) calls :func:`check_dolfinx`
when it is first imported: it imports ``dolfinx_solver`` (when present) ahead of dolfinx, as
the PyPI wheel requires, and refuses a dolfinx older than ``MIN_DOLFINX`` with a clear message.
The versions an install has (``reading_versions``: this package's, Python's and the reading
set's, :data:`READING_SET`; the solver's are ``runs.output.versions``) are said by ``version``.
``MIN_DOLFINX`` is the one statement of the version the code is written and tested for;
pyproject.toml's ``dolfinx-solver-real`` range (the ``solver`` extra) starts there too (a test
checks the two agree). ``DOLFINX_VERSION`` is the checked version, found on first use.

The layout (docs/guide/layout.md): ``config`` -> ``solver`` -> ``model`` -> ``runs`` ->
``results`` -> ``study`` / ``post`` -> ``fitting`` -> ``api`` -> ``cli``; a module imports only from the
layers before its own.
"""

from __future__ import annotations

__version__ = "0.1.0"

MIN_DOLFINX = (0, 11)

API = ("load_scene", "run", "resume", "read_run", "load_study", "run_study", "sensitivity", "load_fit", "fit",
       "log_to_console", "RunResult", "RunFolder", "StudyResult", "SensitivityResult", "FitResult", "Scene", "Study", "Fit",
       "ConfigError", "INPUT_ERRORS", "ResumeError", "SensitivityError", "FitError", "ResultsError")


class DolfinxVersionError(ImportError):
    """The installed dolfinx is too old for this package."""


def check_dolfinx(version: str | None = None) -> str:
    """The installed dolfinx's version (or ``version``, to check a given one); raises
    :class:`DolfinxVersionError` when it is older than ``MIN_DOLFINX``."""
    if version is None:
        try:
            import dolfinx_solver  # noqa: F401 - orders MPI ahead of the compiled bindings
        except ImportError:
            pass
        import dolfinx

        version = dolfinx.__version__
    parts = tuple(int(p) for p in version.split(".")[:2] if p.isdigit())
    if parts < MIN_DOLFINX:
        raise DolfinxVersionError(
            f"vfurrow_fenicsx needs dolfinx >= {'.'.join(map(str, MIN_DOLFINX))}, found {version} "
            "(Debian's python3-dolfinx is too old); run 'make install' to get the PyPI wheel")
    return version


READING_SET = (("numpy", "numpy"), ("h5py", "h5py"), ("matplotlib", "matplotlib"), ("yaml", "pyyaml"),
               ("pydantic", "pydantic"))
"""The reading set (module, distribution): what reading and drawing runs and studies need, the
dependencies of a plain ``pip install`` (pyproject.toml); the solver is the extra ``solver``."""


def package_version(module: str, distribution: str) -> str:
    """The module's ``__version__`` if it is imported, else its distribution's, else the module's
    on import, else "not installed": a run's record names gmsh and matplotlib without importing
    them (about 0.5 s together, bench/README.md section 15d)."""
    import importlib
    import importlib.metadata
    import sys

    found = getattr(sys.modules.get(module), "__version__", None)
    if found:
        return str(found)
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        pass
    try:
        found = getattr(importlib.import_module(module), "__version__", None)
    except Exception:  # missing or broken
        found = None
    return str(found) if found else "not installed"


def reading_versions() -> dict[str, str]:
    """This package's version, Python's, the platform and the reading set's versions: what
    ``version`` says in any install (the solver's, ``runs.output.versions``, only where it imports)."""
    import platform
    import sys

    return {"vfurrow_fenicsx": __version__, "python": sys.version.split()[0], "platform": platform.platform(),
            **{distribution: package_version(module, distribution) for module, distribution in READING_SET}}


def __getattr__(name: str):
    if name in ("read_run", "RunFolder", "ResultsError"):  # api's own, from its source: reading imports no config (pydantic)
        from . import results

        return getattr(results, name)
    if name in API:
        from . import api

        return getattr(api, name)
    if name == "DOLFINX_VERSION":  # the solver layer checks it when first imported
        from .solver import DOLFINX_VERSION

        return DOLFINX_VERSION
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    # the library's calls are loaded on first use (__getattr__), so dir() names them itself
    return sorted((set(globals()) - {"annotations"}) | set(API) | {"DOLFINX_VERSION"})
