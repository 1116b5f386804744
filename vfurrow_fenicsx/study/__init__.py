"""Studies: many cases of one scene from one YAML file, run, recorded and gathered.

Owns, one module each:

- ``file``: the study file and its sweep expanded into validated cases with their ids;
- ``folder``: the study folder (study.yaml, cases/, summary.csv) and which cases are done or
  can be resumed;
- ``runner``: running the cases in this process or side by side (``--jobs``), ``--case``,
  ``--resume``, and :func:`~.runner.run_study`.

Imports: ``results`` (the cases' folders read back), ``runs`` (a case is a run) and ``config``.
"""
