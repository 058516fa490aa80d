"""The case-file schema: every bad table, key, type, range and name is a ``CaseError`` naming
the file, the table and the key, raised by ``load_case`` (so before any solve)."""

from __future__ import annotations

import pytest

from verify.cases.case_file import CaseError, load_case, load_suite

GOOD = """
[case]
name = "x"
study = "Fig. 4b"
claim = "a claim"
suites = ["quick"]

[specimen]
preset = "paper-n20"
n_layers = 8

[mesh]
element_length = 1.0

[solver]
w_max = 8.0
unload = true

[[check]]
metric = "load_at"
w = 6.0
rtol = 0.02

[[check]]
metric = "energy"
atol = 0.05
expect = "finding"
"""

# (old text, new text, what the message must name)
BAD = [
    ("[specimen]", "[specimen_x]", r"unknown table \[specimen_x\]"),
    ('study = "Fig. 4b"', 'study = "Fig. 4b"\ncolour = "red"', r"\[case\] unknown key colour"),
    ('study = "Fig. 4b"', "study = 4", r"\[case\] study"),
    ('name = "x"', 'name = "../../x"', r"\[case\] name"),
    ('name = "x"', 'name = "a b"', r"\[case\] name"),
    ('name = "x"', 'name = ".."', r"\[case\] name"),
    ('name = "x"', "name = 3", r"\[case\] name"),
    ('suites = ["quick"]', 'suites = "quick"', r"\[case\] suites"),
    ('suites = ["quick"]', "suites = []", r"\[case\] suites"),
    ('suites = ["quick"]', 'suites = ["quick"]\nsweep = "colour"', r"\[case\] sweep"),
    ("n_layers = 8", "n_layers = 8\nlayers = 2", r"\[specimen\] unknown key layers"),
    ("n_layers = 8", 'n_layers = "8"', r"\[specimen\] n_layers"),
    ("n_layers = 8", "n_layers = 8.5", r"\[specimen\] n_layers"),
    ("n_layers = 8", "pressure = nan", r"\[specimen\] pressure"),
    ('preset = "paper-n20"', 'preset = "paper-n99"', r"\[specimen\] preset"),
    ("element_length = 1.0", "element_length = 1.0\nsize = 2", r"\[mesh\] unknown key size"),
    ("element_length = 1.0", "element_length = -1.0", r"\[mesh\] element_length"),
    ("element_length = 1.0", 'element_length = "fine"', r"\[mesh\] element_length"),
    ("element_length = 1.0", "element_length = inf", r"\[mesh\] element_length"),
    ("element_length = 1.0", "order = 3", r"\[mesh\] order"),
    ("element_length = 1.0", "element_length = 1e-5", r"\[mesh\] element_length.*cells"),
    ("element_length = 1.0", "elements_per_layer = 0", r"\[mesh\] elements_per_layer"),
    ("element_length = 1.0", "full_model = 1", r"\[mesh\] full_model"),
    ("unload = true", 'unload = "no"', r"\[solver\] unload"),
    ("w_max = 8.0", "w_max = nan", r"\[solver\] w_max"),
    ("w_max = 8.0", "w_max = inf", r"\[solver\] w_max"),
    ("w_max = 8.0", "w_max = 0", r"\[solver\] w_max"),
    ("w_max = 8.0", "w_max = -1", r"\[solver\] w_max"),
    ("w_max = 8.0", 'w_max = "8"', r"\[solver\] w_max"),
    ("w_max = 8.0", "w_max = 1e9", r"\[solver\] w_max"),
    ("unload = true", "unload = true\nk_tangent = -1.0", r"\[solver\] k_tangent"),
    ("unload = true", 'unload = true\nlaw = "nitsche"', r"\[solver\] law: unknown contact law"),
    ("unload = true", "unload = true\nmax_increment = 0.0", r"\[solver\] max_increment"),
    ("unload = true", "unload = true\nsteps = 3", r"\[solver\] steps"),
    ("unload = true", 'unload = true\nvacuum = "Dead"', r"\[solver\] vacuum must be one of"),
    ("unload = true", "unload = true\nvacuum = 1", r"\[solver\] vacuum must be one of"),
    ("rtol = 0.02", 'rtol = "abc"', r"\[\[check\]\] #1: rtol"),
    ("rtol = 0.02", "rtol = -1.0", r"\[\[check\]\] #1: rtol"),
    ("rtol = 0.02", "rtol = nan", r"\[\[check\]\] #1: rtol"),
    ("rtol = 0.02", "rtol = 0.02\natol = 1.0", r"\[\[check\]\] #1: rtol/atol"),
    ("rtol = 0.02", "", r"\[\[check\]\] #1: rtol"),
    ("atol = 0.05", "atol = 0", r"\[\[check\]\] #2: atol"),
    ("rtol = 0.02", "rtol = 0.02\ntolerance = 1", r"\[\[check\]\] #1: unknown key tolerance"),
    ("w = 6.0", "w = 60.0", r"\[\[check\]\] #1: w"),
    ("w = 6.0", 'w = "6"', r"\[\[check\]\] #1: w"),
    ("w = 6.0\n", "", r"\[\[check\]\] #1: w"),
    ('metric = "energy"', 'metric = "energy"\nw = 2.0', r"\[\[check\]\] #2: w"),
    ('metric = "energy"', 'metric = "colour"', r"\[\[check\]\] #2: metric"),
    ('metric = "energy"', "metric = { a = 1 }", r"\[\[check\]\] #2: metric"),
    ('preset = "paper-n20"', "preset = { a = 1 }", r"\[specimen\] preset"),
    ("element_length = 1.0", "element_length = 5e-324", r"\[mesh\] element_length"),
    ('metric = "energy"', 'metric = "energy"\nagainst = "free"', r"#2: against"),
    ('expect = "finding"', 'expect = "maybe"', r"\[\[check\]\] #2: expect"),
    ('expect = "finding"', 'expect = "fail"', r"\[\[check\]\] #2: reason"),
    ('expect = "finding"', 'expect = "fail"\nreason = 3', r"\[\[check\]\] #2: reason"),
    ("rtol = 0.02", 'rtol = 0.02\nreason = "why"', r"\[\[check\]\] #1: reason"),
    ("[mesh]", "mesh = 1\n[meshy]", r"unknown table \[meshy\]"),
    *(
        ("unload = true", f"unload = true\n\n[support]\n{text}", match)
        for text, match in [
            ('type = "rollers"', r"\[support\] type must be one of point, roller"),
            ("type = 1", r"\[support\] type must be one of"),
            ('type = "roller"\nradius = 0', r"\[support\] radius must be a finite radius > 0"),
            ('type = "roller"\nradius = -5.0', r"\[support\] radius must be"),
            ('type = "roller"\nradius = nan', r"\[support\] radius must be finite"),
            ('type = "roller"\nradius = "5"', r"\[support\] radius must be a number"),
            ('type = "roller"\nfriction = -0.1', r"\[support\] friction must be a finite"),
            ('type = "roller"\nfriction = inf', r"\[support\] friction must be finite"),
            ('type = "roller"\ndiameter = 10', r"\[support\] unknown key diameter"),
            ("radius = 5.0", r"\[support\] radius applies to roller supports only"),
            ('type = "roller"\nnose_radius = 0', r"\[support\] nose_radius must be a finite"),
            ('type = "roller"\nnose_radius = "5"', r"\[support\] nose_radius must be a number"),
            ("nose_radius = 5.0", r"\[support\] nose_radius applies to roller supports only"),
        ]
    ),
    *(
        ("unload = true", f"unload = true\n\n[configuration]\n{text}", match)
        for text, match in [
            ('type = "cantilever"', r"\[configuration\] type must be one of three-point, "),
            ("type = 2", r"\[configuration\] type must be one of"),
            ('type = "cantilever-tip"', r"\[configuration\] length: a cantilever-tip case needs"),
            ('type = "cantilever-tip"\nlength = 0', r"\[configuration\] length: must be a finite"),
            ('type = "cantilever-tip"\nlength = -20.0', r"\[configuration\] length: must be"),
            ('type = "cantilever-tip"\nlength = nan', r"\[configuration\] length: must be"),
            ('type = "cantilever-tip"\nlength = "20"', r"\[configuration\] length: must be"),
            ("length = 20.0", r"\[configuration\] length: only for a cantilever"),
            ('type = "cantilever-tip"\nspan = 9', r"\[configuration\] unknown key span"),
            ("q_max = 0.001", r"\[configuration\] q_max: a distributed load is the cantilever's"),
            (
                'type = "cantilever-tip"\nlength = 50.0\nq_max = 0.001',
                r"\[configuration\] q_max: a distributed load is the cantilever's",
            ),
            (
                'type = "cantilever-uniform"\nlength = 50.0',
                r"\[configuration\] q_max: the uniform load needs",
            ),
            (
                'type = "cantilever-uniform"\nlength = 50.0\nq_max = -1.0',
                r"\[configuration\] q_max: must be a finite number > 0",
            ),
            (
                'type = "cantilever-uniform"\nlength = 50.0\nq_max = 0.001',
                r"\[solver\] w_max: not with the uniform load",
            ),
            (
                'type = "cantilever-tip"\nlength = 50.0\n\n[support]\ntype = "roller"',
                r"\[support\] type: 'roller' supports are three-point bending's",
            ),
            ('type = "cantilever-tip"\nlength = 2.0', r"\[solver\] w_max: must be <= the span"),
            (
                'type = "cantilever-tip"\nlength = 50.0\nfield_pressures = [0.001]',
                r"\[configuration\] field_pressures: a distributed load is the cantilever's",
            ),
        ]
    ),
    ('claim = "a claim"', "claim = 'a", "not valid TOML"),
    # the model's domain (analytic.domain): a case compares the FE with the model
    ("n_layers = 8", "n_layers = 8\nthickness = 1e6", r"\[specimen\] thickness: L/\(n h\)"),
    ("n_layers = 8", "n_layers = 8\nspan = 1e-6", r"\[specimen\] span .*L/\(n h\)"),
    ("n_layers = 8", "n_layers = 8\npressure = 1e4", r"\[specimen\] pressure must be <= 0.1013"),
    ("n_layers = 8", "n_layers = 8\nyoungs_modulus = 1e-6", r"youngs_modulus: p/E = 6.8e\+04"),
    ("n_layers = 8", "n_layers = 8\nfriction = 50.0", r"\[specimen\] friction must be <= 5"),
    ("w_max = 8.0", "w_max = 20.0", r"\[solver\] w_max: w_max/L = 0.2 > 0.1"),
    (
        "n_layers = 8",
        "n_layers = 1\nthickness = 10.0",
        r"\[solver\] w_max: bending strain 6 h w_max/L\^2 = 0.048",
    ),
    (
        "unload = true",
        'unload = true\n\n[configuration]\ntype = "cantilever-tip"\nlength = 1.0',
        r"\[configuration\] length / \[specimen\] n_layers .*L/\(n h\) = 2.5",
    ),
    # what the FE resolves and affords (fem.bounds)
    ("unload = true", "unload = true\nk_normal = 1e308", r"\[solver\] k_normal: k h / E"),
    ("unload = true", "unload = true\nk_normal = 10.0", r"\[solver\] k_normal: the vacuum's"),
    ("unload = true", "unload = true\nk_tangent = 1e-3", r"\[solver\] k_tangent: the elastic"),
    ("unload = true", "unload = true\nquadrature_degree = 1000", r"quadrature_degree must be <= 8"),
    ("unload = true", "unload = true\nmax_increment = 1e-5", r"\[solver\] max_increment: .*8e\+05"),
    (
        "unload = true",
        "unload = true\ngrow_factor = 1.0\ninitial_increment = 1e-5",
        r"\[solver\] initial_increment: loading to 8 mm takes at least 8e\+05 steps",
    ),
    *(
        ("unload = true", f'unload = true\n\n[support]\ntype = "roller"\n{text}', match)
        for text, match in [
            ("radius = 1e-3", r"\[support\] radius 0.001 mm is smaller than the mesh resolves"),
            ("radius = 1000.0", r"\[support\] radius must be < L/2 = 50 mm"),
            ("radius = 1e308", r"\[support\] radius must be < L/2"),
            ("nose_radius = 1e-4", r"\[support\] nose_radius .*\[mesh\] refined_length"),
        ]
    ),
    (
        "w_max = 8.0\nunload = true",
        'unload = true\n\n[configuration]\ntype = "cantilever-uniform"\nlength = 50.0\n'
        "q_max = 0.001\nincrement = 1e-9",
        r"\[configuration\] increment: loading to 0.001 MPa takes at least 1e\+06 steps",
    ),
]


@pytest.mark.parametrize(("old", "new", "match"), BAD)
def test_a_bad_case_file_names_file_table_and_key(tmp_path, old, new, match):
    assert old in GOOD
    p = tmp_path / "bad.toml"
    p.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(CaseError, match=match) as err:
        load_case(p)
    message = str(err.value)
    assert message.startswith(str(p)) and "\n" not in message


def test_the_good_file_loads(tmp_path):
    p = tmp_path / "good.toml"
    p.write_text(GOOD)
    case = load_case(p)
    assert case.specimen.n_layers == 8 and case.checks[1].expect == "finding"
    assert case.checks[0].rtol == 0.02 and case.checks[1].atol == 0.05


def test_the_vacuum_model_loads_and_keys_the_cache_only_when_written(tmp_path):
    from fem.vacuum import VacuumModel

    files = {m: tmp_path / f"{m}.toml" for m in ("none", "dead_end_tension", "follower")}
    for model, p in files.items():
        extra = "" if model == "none" else f'\nvacuum = "{model}"'
        p.write_text(GOOD.replace("unload = true", "unload = true" + extra))
    case = {m: load_case(p) for m, p in files.items()}
    assert case["none"].vacuum is VacuumModel.FOLLOWER  # the default
    assert case["dead_end_tension"].vacuum is VacuumModel.DEAD_END_TENSION
    assert case["none"].settings == case["dead_end_tension"].settings  # not a solver setting
    assert case["none"].key() != case["dead_end_tension"].key()
    assert "vacuum" not in case["none"].solver  # the [solver] table as written


def test_the_support_loads_and_keys_the_cache_as_written(tmp_path):
    from fem.rollers import DEFAULT_RADIUS, RollerBending

    tables = {
        "none": "",
        "point": '[support]\ntype = "point"',
        "roller": '[support]\ntype = "roller"',
        "roller-r2.5": '[support]\ntype = "roller"\nradius = 2.5\nfriction = 0.3',
    }
    case = {}
    for name, table in tables.items():
        p = tmp_path / f"{name}.toml"
        p.write_text(GOOD.replace("unload = true", f"unload = true\n\n{table}", 1))
        case[name] = load_case(p)
    assert not case["none"].support.is_roller and case["none"].support_table == {}
    assert case["none"].inputs()["support"] == {}  # no table: written as none
    assert case["point"].inputs()["support"] == {"type": "point"}
    assert case["none"].support.configuration(case["none"].specimen) is None
    roller = case["roller"].support.configuration(case["roller"].specimen)
    assert isinstance(roller, RollerBending) and roller.radius == DEFAULT_RADIUS
    assert roller.friction == 0.0
    assert (case["roller-r2.5"].support.radius, case["roller-r2.5"].support.friction) == (2.5, 0.3)
    keys = {name: c.key() for name, c in case.items()}
    assert len(set(keys.values())) == len(keys)  # written: a key of its own
    assert case["none"].settings == case["roller"].settings  # not a solver setting


def test_expected_failure_with_a_reason_loads(tmp_path):
    p = tmp_path / "xfail.toml"
    p.write_text(GOOD.replace('expect = "finding"', 'expect = "fail"\nreason = "the paper"'))
    check = load_case(p).checks[1]
    assert check.expect == "fail" and check.reason == "the paper"


def test_the_expectation_is_not_part_of_the_cache_key(tmp_path):
    p, q = tmp_path / "a.toml", tmp_path / "b.toml"
    p.write_text(GOOD)
    q.write_text(GOOD.replace('expect = "finding"', 'expect = "fail"\nreason = "the paper"'))
    assert load_case(p).key() == load_case(q).key()


def test_a_missing_or_empty_cases_dir_is_an_error(tmp_path):
    with pytest.raises(CaseError, match="--cases-dir: no such folder"):
        load_suite("quick", tmp_path / "nonexistent")
    with pytest.raises(CaseError, match="--cases-dir: no case of the quick suite"):
        load_suite("quick", tmp_path)


def test_a_cantilever_case_maps_the_specimen_and_keys_the_cache_as_written(tmp_path):
    """[configuration] sets span 2 L_c and no overhang, the model is the analytic cantilever,
    and the inputs hold the table as written ({} for a file without one)."""
    from analytic import Cantilever

    plain, tip = tmp_path / "plain.toml", tmp_path / "tip.toml"
    plain.write_text(GOOD)
    tip.write_text(
        GOOD.replace(
            "unload = true",
            'unload = true\n\n[configuration]\ntype = "cantilever-tip"\nlength = 50.0',
        )
    )
    a, b = load_case(plain), load_case(tip)
    assert a.inputs()["configuration"] == {} and a.model is a.specimen
    assert (b.specimen.span, b.specimen.overhang) == (100.0, 0.0)
    assert isinstance(b.model, Cantilever) and (b.model.length, b.model.load) == (50.0, "tip")
    assert b.inputs()["configuration"] == {"type": "cantilever-tip", "length": 50.0}
    assert a.key() != b.key()


def test_a_uniform_load_case_takes_the_first_slip_metrics_only(tmp_path):
    uniform = (
        GOOD.replace("w_max = 8.0\n", "")
        .replace("w = 6.0\n", "")
        .replace('metric = "load_at"', 'metric = "first_slip_load"')
        .replace(
            "unload = true",
            'unload = true\n\n[configuration]\ntype = "cantilever-uniform"\nlength = 50.0\n'
            "q_max = 0.001",
        )
    )
    p = tmp_path / "uniform.toml"
    p.write_text(uniform)
    with pytest.raises(CaseError, match=r"#2: metric: the uniform load's model gives"):
        load_case(p)
    p.write_text(uniform.replace('metric = "energy"', 'metric = "pre_slip_stiffness"'))
    case = load_case(p)
    assert case.configuration.q_max == 0.001 and case.model.load == "distributed"
    # load-controlled: no deflection to reach (a whole result is not cut at [solver] w_max)
    assert case.peak_deflection is None and case.configuration.field_pressures == ()
    good = uniform.replace('metric = "energy"', 'metric = "pre_slip_stiffness"')
    for pressures, match in [
        ("[0.0005, 0.001]", r"field_pressures: must each be in \(0, q_max = 0.001\) MPa"),
        ("[0]", r"field_pressures: must each be in"),
        ('["1"]', r"field_pressures: must be a list of pressures"),
        ("0.0005", r"field_pressures: must be a list of pressures"),
    ]:
        p.write_text(good.replace("q_max = 0.001", f"q_max = 0.001\nfield_pressures = {pressures}"))
        with pytest.raises(CaseError, match=match):
            load_case(p)
    p.write_text(good.replace("q_max = 0.001", "q_max = 0.001\nfield_pressures = [0.0005]"))
    assert load_case(p).configuration.field_pressures == (0.0005,)
    p.write_text(GOOD)
    assert load_case(p).peak_deflection == 8.0
