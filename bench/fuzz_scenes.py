"""Fuzzed scene files: valid scenes (configs/*.yaml) mangled, each through ``check`` and ``run``.

Owns the mangling (seeded: the same seed gives the same cases) and the rule a case must keep:

- bad input ends with exit status 2 and one line on stderr, ``error: ...``, naming the problem
  (the key or the file the case mangled, where it mangled one);
- a scene that is still valid after its mangling may run instead: exit status 0, 1 with one
  error line (a run that failed cleanly) or 3 with one ``warning: stopped: ...`` line (a located
  limit of the model); never another status, never a traceback;
- nothing is written outside the case's output folder (each case runs in a fresh working folder
  holding a copy of configs/, which is compared before and after; meshes go to the cache of
  ``VFURROW_MESH_CACHE``, outside it).

``run`` gets ``--set`` overrides that keep a valid scene short (tau 0.05 in one step, a coarse
mesh, no XDMF), except for the key the case mangled.

    .venv/bin/python bench/fuzz_scenes.py                  # 240 cases, seed 15, in this process (main)
    .venv/bin/python bench/fuzz_scenes.py --subprocess     # ... each command its own process (slower)
    .venv/bin/python bench/fuzz_scenes.py --cases 40 --seed 3 --verbose

It exits 1 when a case broke the rule and prints the cases that did. tests/cli/test_fuzz.py runs
a subset in-process (``main``) in ``make test``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
SCENES = sorted(p.name for p in CONFIGS.glob("*.yaml"))
MESH_CACHE = str(Path(tempfile.gettempdir()) / "vfurrow-fuzz-meshes")  # outside every case's working folder
NAME = "fuzzed.yaml"  # the mangled scene, beside the copies of the valid ones (their base: works)

#: values of another kind than a leaf's own; the numbers at the edges; the strings
WRONG_TYPES = ["abc", [1, 2], {"a": 1}, True, None, "", "1e3x", [], {}]
EDGE_NUMBERS = [1e300, -1e300, 1e-300, -1e-300, 0, -0.0, -1, 2**63, -(2**63), 1e308 * 10, 3.5, 10**400]
NON_FINITE = [math.nan, math.inf, -math.inf, ".nan", ".inf", "-.inf", "NaN", "Infinity"]
UNICODE = ["αβγ", "𝛼", "\u200b", "e\u0301", "\ufeff", "\x00", "ä" * 300, "1\u00a0000", "١٢٣"]


@dataclass
class Case:
    """One mangled scene: what was done, the file's bytes (None: a directory there) and the key touched."""

    index: int
    kind: str
    what: str
    content: bytes | None
    key: str | None = None
    extra_files: dict[str, bytes | None] = field(default_factory=dict)  # more paths in the working folder


def _leaves(data, prefix=""):
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaves(v, f"{prefix}{k}.") if isinstance(v, dict) and v else [(f"{prefix}{k}", v)]


def _set(data, dotted, value):
    parts = dotted.split(".")
    node = data
    for p in parts[:-1]:
        if not isinstance(node.get(p), dict):
            node[p] = {}
        node = node[p]
    node[parts[-1]] = value


def _dump(data) -> bytes:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True).encode()


def _resolved(scene: str) -> dict:
    """The scene with every key spelt out (check's output), so that every schema key can be mangled."""
    from vfurrow_fenicsx.config import load_scene

    data = load_scene(CONFIGS / scene).to_dict()
    data.pop("name", None)
    return data


def make_cases(seed: int, n: int) -> list[Case]:
    """``n`` mangled scenes, the same for the same seed."""
    rng = random.Random(seed)
    resolved = {s: _resolved(s) for s in SCENES}
    kinds = ["wrong_type", "unknown_key", "truncated", "edge_number", "non_finite", "unicode", "empty",
             "directory", "missing_base", "bad_base", "structure", "bytes"]
    cases = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        scene = rng.choice(SCENES)
        text = (CONFIGS / scene).read_bytes()
        data = yaml.safe_load(text) or {}
        full = resolved[scene]
        leaves = [k for k, _ in _leaves(full)]
        key = rng.choice(leaves)
        if kind == "wrong_type":
            value = rng.choice(WRONG_TYPES)
            _set(data, key, value)
            cases.append(Case(i, kind, f"{scene}: {key} = {value!r}", _dump(data), key))
        elif kind == "unknown_key":
            where = rng.choice(["", *{k.split(".")[0] + "." for k in leaves}])
            name = rng.choice(["colour", "mesh_size", "E", "tau", "dimension", "x.y", "ünïcode", "1", "null"])
            if where:
                data.setdefault(where[:-1], {})
                if not isinstance(data[where[:-1]], dict):
                    data[where[:-1]] = {}
                data[where[:-1]][name] = rng.choice([1, "a", None])
            else:
                data[name] = rng.choice([1, "a", None, {"k": 1}])
            cases.append(Case(i, kind, f"{scene}: unknown {where}{name}", _dump(data), f"{where}{name}"))
        elif kind == "truncated":
            cut = rng.randrange(1, max(2, len(text)))
            cases.append(Case(i, kind, f"{scene}: cut at byte {cut} of {len(text)}", text[:cut]))
        elif kind == "edge_number":
            value = rng.choice(EDGE_NUMBERS)
            _set(data, key, value)
            raw = _dump(data)
            if value == 10**400:  # YAML's own spelling of a number no float holds
                raw = raw.replace(str(value).encode(), b"1.0e+400")
            cases.append(Case(i, kind, f"{scene}: {key} = {str(value)[:20]}", raw, key))
        elif kind == "non_finite":
            value = rng.choice(NON_FINITE)
            _set(data, key, value)
            cases.append(Case(i, kind, f"{scene}: {key} = {value!r}", _dump(data), key))
        elif kind == "unicode":
            value = rng.choice(UNICODE)
            if rng.random() < 0.5:
                _set(data, key, value)
                cases.append(Case(i, kind, f"{scene}: {key} = {value!r}", _dump(data), key))
            else:
                section = key.split(".")[0]
                if isinstance(data.get(section), dict):
                    data[section][value] = 1
                else:
                    data[value] = 1
                cases.append(Case(i, kind, f"{scene}: a key {value!r} in {section}", _dump(data), section))
        elif kind == "empty":
            content = rng.choice([b"", b"\n", b"# only a comment\n", b"---\n", b"...\n", b"~\n", b"---\n---\n"])
            cases.append(Case(i, kind, f"empty file {content!r}", content))
        elif kind == "directory":
            if rng.random() < 0.5:
                cases.append(Case(i, kind, "the scene path is a directory", None))
            else:
                data["base"] = "adir.yaml"
                cases.append(Case(i, kind, f"{scene}: base: a directory", _dump(data), "base",
                                  {"adir.yaml": None}))
        elif kind == "missing_base":
            data["base"] = rng.choice(["nowhere.yaml", "../nowhere.yaml", "sub/none.yaml", "/nonexistent/x.yaml"])
            cases.append(Case(i, kind, f"{scene}: base: {data['base']}", _dump(data), "base"))
        elif kind == "bad_base":
            choice = rng.randrange(4)
            if choice == 0:
                data["base"] = NAME  # itself
                what = "base: itself"
            elif choice == 1:
                data["base"] = rng.choice([1, [NAME], {"a": 1}, "", " "])
                what = f"base: {data['base']!r}"
            elif choice == 2:
                data["base"] = "broken.yaml"
                what = "base: a truncated scene"
                cases.append(Case(i, kind, f"{scene}: {what}", _dump(data), "base",
                                  {"broken.yaml": text[: max(1, len(text) // 2)] + b"\n  : [\n"}))
                continue
            else:
                data["base"] = "list.yaml"
                what = "base: a YAML list"
                cases.append(Case(i, kind, f"{scene}: {what}", _dump(data), "base", {"list.yaml": b"- 1\n- 2\n"}))
                continue
            cases.append(Case(i, kind, f"{scene}: {what}", _dump(data), "base"))
        elif kind == "structure":
            section = key.split(".")[0]
            variants = [
                (b"- a\n- b\n", "a YAML list"), (b"42\n", "a number"), (b"just text\n", "a string"),
                (_dump({**data, section: [1, 2]}), f"{section}: a list"),
                (_dump({**data, section: "x"}), f"{section}: a string"),
                (text + b"\n" + text, "the scene twice (duplicate keys)"),
                (b"\t" + text, "a tab at the start"),
                (b"a: &x [*x]\n", "a recursive alias"),
                (b"geometry: !!python/object/apply:os.system ['echo hi']\n", "a python tag"),
                (_dump({**data, section: {"a": {"b": {"c": {"d": 1}}}}}), f"{section}: nested unknowns"),
            ]
            content, what = rng.choice(variants)
            cases.append(Case(i, kind, f"{scene}: {what}", content, section))
        else:  # bytes
            variants = [(b"\xff\xfe\x00\x00garbage", "UTF-32 BOM and garbage"), (bytes(rng.randrange(256) for _ in range(64)),
                        "64 random bytes"), (b"\xef\xbb\xbf" + text, "a UTF-8 BOM"), (text.replace(b":", b"\xc3", 1),
                        "a broken UTF-8 sequence"), (b"\x00" * 16, "NUL bytes"), (text.replace(b"\n", b"\r\n"), "CRLF")]
            content, what = rng.choice(variants)
            cases.append(Case(i, kind, f"{scene}: {what}", content))
    return cases


def run_overrides(case: Case, dimension_3d: bool = True) -> list[str]:
    """``--set`` arguments that keep a valid scene short, but for the key the case mangled."""
    sets = {"load.tau_end": "0.05", "load.steps": "1", "load.min_step": "0.01", "output.xdmf": "false",
            "mesh.size": "30", "mesh.size_circumferential": "null", "mesh.size_axial": "null", "preset": "paper"}
    touched = (case.key or "").split(".")[0]
    out = []
    for k, v in sets.items():
        if case.key and (k == case.key or k.split(".")[0] == touched and case.kind in ("structure", "unicode")):
            continue
        out += ["--set", f"{k}={v}"]
    return out


def prepare(case: Case, work: Path) -> Path:
    """A fresh working folder with configs/ copied and the mangled scene in it; the scene's path."""
    shutil.copytree(CONFIGS, work / "configs", ignore=shutil.ignore_patterns("studies"))
    target = work / "configs" / NAME
    for name, content in case.extra_files.items():
        path = work / "configs" / name
        path.mkdir() if content is None else path.write_bytes(content)
    if case.content is None:
        target.mkdir()
    else:
        target.write_bytes(case.content)
    return target


def snapshot(folder: Path, skip: Path) -> dict[str, tuple[int, int]]:
    """Every file and folder under ``folder`` but ``skip``: size and mtime."""
    out = {}
    for root, dirs, files in os.walk(folder):
        r = Path(root)
        if r == skip or skip in r.parents:
            dirs[:] = []
            continue
        for name in dirs + files:
            p = r / name
            if p == skip:
                continue
            st = p.lstat()
            out[str(p.relative_to(folder))] = (st.st_size if p.is_file() else -1, st.st_mtime_ns)
    return out


@dataclass
class Outcome:
    case: Case
    command: str
    status: int
    stderr: str
    seconds: float
    written_outside: list[str]

    def names_the_problem(self, line: str) -> bool:
        """Whether the error line names the key or the file the case mangled (a mangling of the YAML
        itself, a truncation or an empty file, is named by whatever key or line it broke)."""
        case = self.case
        if case.kind in ("structure", "unicode", "truncated", "empty"):
            return True
        named = {case.key, (case.key or "").split(".")[-1], NAME, *case.extra_files} - {None, ""}
        return any(n in line for n in named)

    def problems(self) -> list[str]:
        """What broke the rule ([] when the case kept it)."""
        bad = []
        lines = [line for line in self.stderr.strip().splitlines() if line.strip()]
        errors = [line for line in lines if line.startswith("error: ")]
        if "Traceback" in self.stderr:
            bad.append("a traceback")
        if self.status not in (0, 1, 2, 3):
            bad.append(f"exit status {self.status}")
        if self.status == 3 and (self.command != "run" or errors or not any(
                line.startswith("warning: stopped: ") for line in lines)):
            bad.append("status 3 (stopped at the model's limit) without its one warning line")
        if self.status == 2 and not (len(errors) == 1 and errors[0] == lines[-1]):
            bad.append(f"status 2 with {len(errors)} error lines")
        if self.status == 1 and (self.command == "check" or len(errors) != 1 or "internal error" in self.stderr):
            bad.append("status 1: " + (errors[-1] if errors else "no error line"))
        if self.status == 2 and errors and not self.names_the_problem(errors[0]):
            bad.append("the error line names neither the key nor the file mangled")
        if self.written_outside:
            bad.append("wrote outside its output folder: " + ", ".join(self.written_outside[:5]))
        return bad


def run_one(case: Case, command: str, call) -> Outcome:
    """Run ``command`` on the case in a fresh working folder; ``call(argv, cwd) -> (status, stderr)``."""
    with tempfile.TemporaryDirectory(prefix="vfurrow-fuzz-") as tmp:
        work = Path(tmp)
        scene = prepare(case, work)
        out = work / "out"
        before = snapshot(work, out)
        argv = [command, str(scene.relative_to(work))]
        if command == "run":
            argv += ["--output", "out", *run_overrides(case)]
        t0 = time.perf_counter()
        status, stderr = call(argv, work)
        seconds = time.perf_counter() - t0
        after = snapshot(work, out)
        changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
        return Outcome(case, command, status, stderr, seconds, changed)


def subprocess_call(timeout: float):
    def call(argv, cwd):
        env = {**os.environ, "VFURROW_MESH_CACHE": MESH_CACHE}
        try:
            p = subprocess.run([sys.executable, "-m", "vfurrow_fenicsx", *argv, "-q"], cwd=cwd, env=env,
                               capture_output=True, text=True, errors="replace", timeout=timeout)
        except subprocess.TimeoutExpired:
            return -9, f"timed out after {timeout:g} s"
        return p.returncode, p.stderr
    return call


def inprocess_call(argv, cwd):
    """``main(argv)`` in ``cwd`` with stderr captured (the logging handlers write to sys.stderr)."""
    from vfurrow_fenicsx.cli import main

    err = io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                status = main([*argv, "-q"])
            except SystemExit as exc:
                status = exc.code if isinstance(exc.code, int) else 2
            except BaseException:  # a traceback is what the rule forbids: show it
                import traceback

                traceback.print_exc(file=err)
                status = -1
    finally:
        os.chdir(here)
    return status, err.getvalue()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=15)
    ap.add_argument("--cases", type=int, default=240, help="mangled scenes (each through check and run)")
    ap.add_argument("--timeout", type=float, default=300.0, help="s per command")
    ap.add_argument("--verbose", action="store_true", help="print every case's outcome")
    ap.add_argument("--subprocess", action="store_true", help="each command as its own process")
    args = ap.parse_args(argv)
    cases = make_cases(args.seed, args.cases)
    os.environ["VFURROW_MESH_CACHE"] = MESH_CACHE
    call = subprocess_call(args.timeout) if args.subprocess else inprocess_call
    t0 = time.perf_counter()
    tally: dict[tuple[str, int], int] = {}
    broken = []
    for case in cases:
        for command in ("check", "run"):
            o = run_one(case, command, call)
            tally[(command, o.status)] = tally.get((command, o.status), 0) + 1
            last = (o.stderr.strip().splitlines() or [""])[-1]
            if args.verbose or o.problems():
                print(f"{case.index:4d} {case.kind:12s} {command:5s} {o.status:3d} {o.seconds:5.1f}s  {case.what[:70]}"
                      f"\n     {last[:240]}", flush=True)
            if o.problems():
                broken.append((o, o.problems()))
                print(f"     BROKEN: {'; '.join(o.problems())}", flush=True)
    how = "as processes" if args.subprocess else "in one process"
    print(f"\n{len(cases)} cases x (check, run) in {time.perf_counter() - t0:.0f} s {how}, seed {args.seed}")
    for (command, status), n in sorted(tally.items()):
        print(f"  {command:5s} exit {status}: {n}")
    print(f"{len(broken)} broke the rule")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
