"""Scene validation: every bad input names its key, exits with status 2, no traceback."""

import math
import re

import pytest

from vfurrow_fenicsx.cli import main
from vfurrow_fenicsx.config import ConfigError, get_key, load_scene, parse_scene, schema_markdown, set_key


@pytest.mark.parametrize("override, message", [
    ("geometry.lenght=400", "geometry.lenght: unknown key"),
    ("nosuch.key=1", "nosuch.key: unknown key"),
    ("mesh.degree=three", "mesh.degree"),
    ("geometry.length=-5", "geometry.length"),
    ("geometry.diameter=0", "geometry.diameter"),
    ("geometry.thickness=95", "geometry.thickness: must be smaller than the radius"),
    ("material.nu=0.5", "material.nu"),
    ("material.nu=-0.1", "material.nu"),
    ("active.alpha=-1", "active.alpha"),
    ("load.tau_end=0", "load.tau_end"),
    ("active.wedge=cubic", "active.wedge"),
])
def test_bad_values_name_the_key(override, message):
    with pytest.raises(ConfigError) as err:
        load_scene(None, [override])
    assert message in str(err.value)


def test_set_without_equals():
    with pytest.raises(ConfigError, match="expected KEY=VALUE"):
        load_scene(None, ["active.alpha"])


def test_missing_file():
    with pytest.raises(ConfigError, match="config file not found"):
        load_scene("no/such/scene.yaml")


def test_cli_exit_status_and_message(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("geometry:\n  thickness: 200\n")
    for argv in (["check", str(bad)], ["check", "no/such.yaml"], ["run", str(bad)],
                 ["check", "configs/smoke.yaml", "--set", "active.alpha"],
                 ["check", "configs/smoke.yaml", "--set", "load.steps=many"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and "Traceback" not in err and err.count("\n") == 1


def test_overrides_are_typed_by_the_schema():
    s = load_scene("configs/smoke.yaml", ["active.alpha=6", "mesh.degree=2", "solver.petsc_options.snes_rtol=1e-6"])
    assert s.active.alpha == 6.0 and s.mesh.degree == 2
    assert s.solver.petsc_options["snes_rtol"] == 1e-6
    assert s.solver.petsc_options["pc_type"] == "cholesky"  # defaults kept under an override


TABLE = "activation.constriction.table=[[0, 1], [20, 1], [40, 0.2], [60, 0]]"


def test_a_tables_single_factor_is_a_key_that_needs_the_table():
    s = load_scene("configs/smoke.yaml", ["activation.constriction.profile=table", TABLE,
                                          "activation.constriction.table.2=0.5"])
    assert s.activation.constriction.table == [(0, 1), (20, 1), (40, 0.5), (60, 0)]  # the distance kept
    assert get_key(s.to_dict(), "activation.constriction.table.2") == 0.5
    # a mapping from Python may give the table as tuples
    data = {"activation": {"constriction": {"profile": "table", "table": ((0, 1), (30, 0.8))}}}
    set_key(data, "activation.constriction.table.1", 0.6)
    assert data["activation"]["constriction"]["table"] == [[0, 1], [30, 0.6]]
    with pytest.raises(ConfigError, match="load.stops.0: the scene has no value there"):
        get_key({"load": {"stops": [0.5]}}, "load.stops.0")  # lists are indexed only as a table's pairs
    for overrides, message in [
            (["activation.constriction.table.2=0.5"], "activation.constriction.table is not set (give the whole table"),
            (["activation.constriction.profile=table", TABLE, "activation.constriction.table.4=0.5"],
             "the table activation.constriction.table has 4 pairs (0 to 3)"),
            (["activation.constriction.profile=table", TABLE, "activation.constriction.table.1=much"],
             "a table's factor is a number, got 'much'"),
            (["activation.constriction.profile=table", TABLE, "activation.constriction.table.1=-1"], "factors >= 0"),
            (["activation.anything.table.1=1"], "activation.anything.table.1: unknown key"),
            (["activation.constriction.profile=table", TABLE, "activation.constriction.table.01=0.5"],
             "activation.constriction.table.01: unknown key")]:  # one spelling of a pair
        with pytest.raises(ConfigError, match=re.escape(message)):
            load_scene("configs/smoke.yaml", overrides)


def test_alpha_resolution():
    assert load_scene(None, ["active.alpha=4"]).active.rates == pytest.approx((0.6, 0.15))
    assert load_scene(None, ["active.alpha=inf"]).active.rates == (0.6, 0.0)
    assert math.isinf(load_scene(None, ["active.alpha=inf"]).active.alpha)
    assert load_scene(None, ["active.alpha=0", "active.rate_el=0.2"]).active.rates == (0.0, 0.2)
    with pytest.raises(ConfigError, match="active.rate_el"):
        load_scene(None, ["active.alpha=0"])
    with pytest.raises(ConfigError, match="contradicts"):
        load_scene(None, ["active.alpha=4", "active.rate_el=0.3"])
    with pytest.raises(ConfigError, match="contradicts"):
        load_scene(None, ["active.alpha=inf", "active.rate_el=0.3"])
    with pytest.raises(ConfigError, match="active.rate_ac: must be positive"):
        load_scene(None, ["active.alpha=4", "active.rate_ac=0"])
    assert load_scene(None, ["active.alpha=4", "active.rate_el=0.15"]).active.rates == pytest.approx((0.6, 0.15))


def test_the_exact_elimination_takes_no_options():
    with pytest.raises(ConfigError, match="bordered_"):
        load_scene(None, ["solver.petsc_options.bordered_ksp_type=gmres"])


def test_scene_builds_only_what_it_asks_for():
    with pytest.raises(ConfigError, match="geometry.symmetry"):
        load_scene(None, ["geometry.dimension=2", "geometry.symmetry=quarter"])
    with pytest.raises(ConfigError, match="border_width"):
        load_scene(None, ["mesh.layers=2"])


def test_schema_doc_lists_every_key():
    doc = schema_markdown()
    for key in ("geometry.border_width", "active.alpha", "yolk.penalty", "solver.petsc_options", "output.dir"):
        assert f"`{key}`" in doc


def test_shipped_configs_validate():
    import pathlib

    for path in sorted(pathlib.Path("configs").glob("*.yaml")):
        load_scene(path)


def test_docs_config_is_generated_from_the_schema():
    import pathlib

    assert pathlib.Path("docs/config.md").read_text() == schema_markdown(), "run 'make docs'"


@pytest.mark.parametrize("alpha, rates", [("0", (0.0, 0.75)), ("1", (0.375, 0.375)), ("4", (0.6, 0.15)),
                                          ("inf", (0.75, 0.0))])
def test_rate_sum_is_split_by_alpha(alpha, rates):
    """rate_sum gives finite rates at alpha = 0 and inf, and the paper's reference at alpha = 4."""
    sc = load_scene(None, [f"active.alpha={alpha}", "active.rate_sum=0.75"])
    assert sc.active.rates == pytest.approx(rates)
    assert parse_scene(sc.to_dict()).active.rates == pytest.approx(rates)  # the resolved scene reloads


def test_rate_sum_refuses_a_contradicting_rate():
    with pytest.raises(ConfigError, match="active.rate_ac: 0.5 contradicts rate_sum = 0.75"):
        load_scene(None, ["active.rate_sum=0.75", "active.rate_ac=0.5"])


def _get(sc, dotted):
    obj = sc
    for part in dotted.split("."):
        obj = obj[part] if isinstance(obj, dict) else getattr(obj, part)
    return obj


def test_presets_set_their_keys_and_the_scenes_own_keys_win(tmp_path):
    from vfurrow_fenicsx.config import PRESETS, flatten

    assert set(PRESETS) == {"fast", "default", "accurate", "paper", "converged"}
    assert PRESETS["paper"] == {2: {}, 3: {}}  # the paper's discretisation is the schema's own
    for name, by_dimension in PRESETS.items():
        for dimension in (2, 3):
            assert by_dimension[dimension] or name == "paper", (name, dimension)
            # layers need a smooth region border
            border = {"border_width": 8.0} if flatten(by_dimension[dimension]).get("mesh.layers", 1) > 1 else {}
            sc = parse_scene({"preset": name, "geometry": {"dimension": dimension, **border}})
            assert sc.preset == name
            for dotted, value in flatten(by_dimension[dimension]).items():
                assert _get(sc, dotted) == value, (name, dimension, dotted)
    # the 3D continuum's element (bench/continuum_3d.py): Q2 with 4 layers graded 4.5 to 16 um round the
    # body, 16 um along it, within 0.21 % of the 3D reference's h, g and h/g
    sc = parse_scene({"preset": "converged", "geometry": {"dimension": 3, "border_width": 8.0}})
    assert (sc.mesh.degree, sc.mesh.layers, sc.mesh.circumferential, sc.mesh.size_dorsal, sc.mesh.axial) == (
        2, 4, 4.5, 16.0, 16.0)
    assert (sc.load.steps, sc.vitelline.method) == (5, "penalty")
    # a key of the scene, of its base scene or of --set wins over the preset's
    base = tmp_path / "base.yaml"
    base.write_text("mesh:\n  size: 7.5\n")
    child = tmp_path / "child.yaml"
    child.write_text("base: base.yaml\npreset: fast\nload:\n  steps: 7\n")
    sc = load_scene(child, ["mesh.degree=1"])
    assert sc.mesh.size == 7.5 and sc.load.steps == 7 and sc.mesh.degree == 1
    # the scene's own mesh.size sizes the mesh uniformly: none of the preset's sizes apply
    assert sc.mesh.circumferential == sc.mesh.axial == 7.5 and not sc.mesh.graded
    assert load_scene(child, ["mesh.size_dorsal=15"]).mesh.graded  # unless it grades it itself
    assert load_scene(None, ["preset=accurate"]).preset == "accurate"
    with pytest.raises(ConfigError,
                       match="preset: unknown preset 'quick'; choose from fast, default, accurate, paper, converged"):
        parse_scene({"preset": "quick"})
    with pytest.raises(ConfigError, match="preset: null is not a preset; choose from"):
        parse_scene({"preset": None})


@pytest.mark.parametrize("dimension", [2, 3])
def test_a_scene_without_a_preset_gets_the_default_one_and_paper_keeps_the_schemas_keys(dimension):
    from vfurrow_fenicsx.config import DEFAULT_PRESET, PRESETS, flatten

    plain = load_scene(None, [f"geometry.dimension={dimension}"])
    assert plain.preset == DEFAULT_PRESET == "default"
    for dotted, value in flatten(PRESETS["default"][dimension]).items():
        assert _get(plain, dotted) == value, dotted
    paper = load_scene(None, [f"geometry.dimension={dimension}", "preset=paper"])
    assert (paper.mesh.circumferential, paper.mesh.axial, paper.load.steps, paper.vitelline.method) == \
        (12.0, 12.0, 19, "nullspace")
    assert not paper.mesh.graded
    # the resolved scene names its preset and reloads to itself
    assert all(parse_scene(sc.to_dict()).to_dict() == sc.to_dict() for sc in (plain, paper))
    if dimension == 3:  # and so does a full 3D body on its preset's own mesh (presets.FULL_BODY_3D)
        for keys in (["geometry.mesoderm_center=20"], ["geometry.symmetry=full", "preset=fast"]):
            full = load_scene(None, ["geometry.dimension=3", *keys])
            assert "preset's mesh" in full.body_reason and parse_scene(full.to_dict()).to_dict() == full.to_dict()


def test_a_full_3d_body_takes_its_presets_own_keys_under_the_scenes(tmp_path):
    from vfurrow_fenicsx.config import FULL_BODY_3D, flatten

    assert flatten(FULL_BODY_3D["default"]) == {"mesh.size_circumferential": 3.0}
    # a key of a base scene wins over the full body's preset keys, and is not said to be the preset's
    base = tmp_path / "base.yaml"
    base.write_text("mesh:\n  size_circumferential: 2.5\n")
    child = tmp_path / "child.yaml"
    child.write_text("base: base.yaml\ngeometry:\n  symmetry: full\n")
    sc = load_scene(child)
    assert sc.mesh.circumferential == 2.5 and "preset's mesh" not in sc.body_reason
    # a key the scene sets to the preset's own value is the scene's, not the preset's
    own = load_scene(None, ["geometry.symmetry=full", "mesh.size_circumferential=3"])
    assert own.mesh.circumferential == 3.0 and "preset's mesh" not in own.body_reason
    taken = load_scene(None, ["geometry.symmetry=full"])
    assert taken.body_reason.endswith("on the default preset's mesh for a full 3D body (mesh.size_circumferential=3: "
                                      "its lips carry the flanks' self-contact, docs/model.md section 9)")
    # a full body valid on its own mesh only is not refused for the mesh it does not use
    long = {"geometry": {"dimension": 3, "length": 700000.0}}
    with pytest.raises(ConfigError, match="mesh.size_circumferential: the mesh would have about 1.1e"):
        parse_scene({**long, "geometry": {**long["geometry"], "symmetry": "half"}})
    assert parse_scene({**long, "geometry": {**long["geometry"], "symmetry": "full"}}).mesh.circumferential == 3.0
    # another body of the same mesh (a half body compared with the full one)
    half = load_scene(None, ["geometry.symmetry=half", *taken.mesh_keys()])
    assert (half.mesh.circumferential, half.mesh.axial, half.mesh.size_dorsal) == (3.0, 16.0, 8.0)


def test_rate_norm_makes_tau_the_distance_along_a_ray():
    import math

    from vfurrow_fenicsx.config import ConfigError, load_scene

    for alpha in (0.0, 0.5, 4.0, math.inf):
        a = load_scene(None, [f"active.alpha={alpha}", "active.rate_norm=1"]).active
        rate_ac, rate_el = a.rates
        assert math.hypot(rate_ac, rate_el) == pytest.approx(1.0, rel=1e-12)
        if 0 < alpha < math.inf:
            assert rate_ac / rate_el == pytest.approx(alpha, rel=1e-12)
    assert load_scene(None, ["active.alpha=0", "active.rate_norm=2"]).active.rates == (0.0, 2.0)
    with pytest.raises(ConfigError, match="rate_sum or rate_norm, not both"):
        load_scene(None, ["active.rate_sum=0.75", "active.rate_norm=1"])


@pytest.mark.parametrize("override, message", [
    ("geometry.lenght=400", "geometry.lenght: unknown key; did you mean geometry.length?"),
    ("mesh.sise=4", "mesh.sise: unknown key; did you mean mesh.size?"),
    ("geomtry.length=400", "geomtry.length: unknown key"),
    ("nosuch.key=1", "nosuch.key: unknown key"),
])
def test_unknown_keys_say_what_was_meant(override, message):
    with pytest.raises(ConfigError) as err:
        load_scene(None, [override])
    assert str(err.value) == message or (message in str(err.value) and "did you mean" not in message)
    assert "did you mean" not in str(err.value) or message.endswith("?")


def test_a_typo_in_a_scene_file_and_a_study_given_to_run(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("geomtry: {dimension: 2}\n")
    with pytest.raises(ConfigError, match="geomtry: unknown key; did you mean geometry"):
        load_scene(bad)
    with pytest.raises(ConfigError, match="this looks like a study file; run it with 'python -m vfurrow_fenicsx study"):
        load_scene("configs/studies/alpha_2d.yaml")


def test_every_error_of_a_scene_in_one_message_one_line_each(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("active: {alpha: -1}\nmesh: {size: -3}\nyolk: {volume_fraction: 0.9}\n")
    with pytest.raises(ConfigError) as err:
        load_scene(bad, ["geometry.lenght=400", "load.steps=many"])
    assert str(err.value).splitlines() == [
        "geometry.lenght: unknown key; did you mean geometry.length?",
        "mesh.size: Input should be greater than 0 (got -3)",
        "active.alpha: Input should be greater than or equal to 0 (got -1)",
        "yolk.volume_fraction: Input should be less than 0.5 (got 0.9)",
        "load.steps: Input should be a valid integer, unable to parse string as an integer (got 'many')",
    ]
    assert main(["check", str(bad), "--set", "geometry.lenght=400"]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 4 and all(ln.startswith("error: ") for ln in lines)
    assert lines[0] == "error: geometry.lenght: unknown key; did you mean geometry.length?"


def test_a_study_case_names_itself_on_each_of_its_errors(tmp_path):
    from vfurrow_fenicsx.study.file import load_study

    study = tmp_path / "s.yaml"
    study.write_text("scene: {}\nsweep:\n  cases:\n    - {active.alpha: -1, mesh.size: -3}\n")
    with pytest.raises(ConfigError) as err:
        load_study(study)
    lines = str(err.value).splitlines()
    assert len(lines) == 2 and all(ln.startswith("case 0 (active.alpha=-1_mesh.size=-3): ") for ln in lines)
