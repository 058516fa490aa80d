"""Every entry point with bad inputs: exit code 2 and one line naming the option (or the case
file's table and key), no traceback, before any work (nothing is written, nothing solved).

Driven in-process through ``verify.cli.main``: a table of bad values per command, and
hypothesis over the numeric options of ``layerjam analytic`` (any float a user can type:
NaN, inf, negative, zero, subnormal, huge).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_cases_schema import BAD, GOOD

from verify.cli import main

REPO = Path(__file__).resolve().parents[2]


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    capsys.readouterr()  # drop what an earlier example printed before its work started
    code = main(argv)
    err = capsys.readouterr().err
    return code, err


def assert_one_line(code: int, err: str, name: str) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and name in lines[0], (name, err)


@pytest.fixture
def blocker(tmp_path: Path) -> Path:
    f = tmp_path / "a-file"
    f.write_text("in the way")
    return f


def paths(tmp: Path, blocker: Path) -> dict[str, str]:
    return {"FILE": str(blocker), "UNDER": str(blocker / "x"), "OUT": str(tmp / "out")}


ANALYTIC = [
    (["--friction", "-1"], "--friction"),
    (["--pressure", "-0.1"], "--pressure"),
    (["--thickness", "1e-300"], "--thickness"),
    (["--thickness", "0"], "--thickness"),
    (["--thickness", "abc"], "--thickness"),
    (["--width", "inf"], "--width"),
    (["--span", "nan"], "--span"),
    (["--youngs-modulus", "1e300"], "--youngs-modulus"),
    (["--poisson-ratio", "0.5"], "--poisson-ratio"),
    (["--n-layers", "0"], "--n-layers"),
    (["--n-layers", "10000"], "--n-layers"),
    (["--n-layers", "2.5"], "--n-layers"),
    (["--preset", "paper-n99"], "--preset"),
    (["--w-max", "1e9"], "--w-max"),
    (["--w-max", "0"], "--w-max"),
    (["--w-max", "-1"], "--w-max"),
    (["--w-max", "nan"], "--w-max"),
    (["--w-max", "inf"], "--w-max"),
    (["--study", "n_layers=100000"], "--study"),
    (["--study", "n_layers=0,4"], "--study"),
    (["--study", "n_layers=1"], "--study"),
    (["--study", "colour=1"], "--study"),
    (["--study", "pressure=a,b"], "--study"),
    (["--study", "pressure="], "--study"),
    (["--study", "pressure=nan"], "--study"),
    (["--thickness-budget", "-1"], "--thickness-budget"),
    (["--thickness-budget", "nan"], "--thickness-budget"),
    (["--thickness-budget", "0.01"], "--thickness-budget"),
    (["--out", "FILE"], "--out"),
    (["--out", "UNDER"], "--out"),
    (["--out", ""], "--out"),  # Path("") is the working folder
    # the model's domain (analytic.domain)
    (["--thickness", "1e6"], "--thickness"),
    (["--span", "1e-6"], "--span"),
    (["--n-layers", "300"], "--n-layers"),
    (["--pressure", "0.2"], "--pressure"),
    (["--youngs-modulus", "1e-6"], "--youngs-modulus"),
    (["--youngs-modulus", "1e7"], "--youngs-modulus"),
    (["--friction", "50"], "--friction"),
    (["--study", "pressure=0.05,0.2"], "--study"),
    (["--study", "n_layers=8,300"], "--study"),
    (["--configuration", "cantilever-tip", "--length", "1"], "--length"),
]


@pytest.mark.parametrize(("args", "name"), ANALYTIC)
def test_analytic_refuses_bad_values(args, name, tmp_path, blocker, capsys):
    p = paths(tmp_path, blocker)
    argv = ["analytic", "--out", p["OUT"], "--no-plot", *[p.get(a, a) for a in args]]
    assert_one_line(*run(argv, capsys), name)
    assert not (tmp_path / "out").exists()  # nothing written before the check


def test_analytic_runs_zero_friction_and_pressure(tmp_path, capsys):
    for option in ("--friction", "--pressure"):
        out = tmp_path / option
        assert main(["analytic", option, "0", "--out", str(out), "--no-plot"]) == 0
        assert (out / "curve.csv").is_file()
    assert "not applicable" in capsys.readouterr().out


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    option=st.sampled_from(["--thickness", "--span", "--pressure", "--friction", "--w-max"]),
    value=st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e300]),
)
def test_analytic_any_float_exits_0_or_2_with_one_line(option, value, tmp_path, capsys):
    code, err = run(
        ["analytic", option, repr(value), "--out", str(tmp_path / "o"), "--no-plot"], capsys
    )
    if code == 2:  # a span shorter than the default w_max = 8 mm: --w-max is the one named
        assert_one_line(code, err, "--w-max" if option == "--span" and "--w-max" in err else option)
    else:  # or a warning, in one line, where the model is stretched (analytic.domain)
        lines = err.splitlines()
        warned = len(lines) == 1 and lines[0].startswith("layerjam analytic: warning: ")
        assert code == 0 and (not err or warned) and math.isfinite(value), (option, value, err)


SOLVE = [
    (["--w-max", "-1"], "--w-max"),
    (["--w-max", "0"], "--w-max"),
    (["--w-max", "inf"], "--w-max"),
    (["--w-max", "nan"], "--w-max"),
    (["--w-max", "1e9"], "--w-max"),
    (["--k-normal=-1e6"], "--k-normal"),
    (["--k-tangent", "0"], "--k-tangent"),
    (["--max-increment", "nan"], "--max-increment"),
    (["--max-increment", "0"], "--max-increment"),
    (["--fields-at", "-1", "nan", "5"], "--fields-at"),
    (["--fields-at", "9"], "--fields-at"),
    (["--element-length", "0"], "element_length"),
    (["--elements-per-layer", "0"], "elements_per_layer"),
    (["--order", "3"], "--order"),
    (["--n-layers", "-2"], "--n-layers"),
    (["--pressure", "nan"], "--pressure"),
    (["--vacuum", "deadload"], "--vacuum"),
    (["--vacuum", ""], "--vacuum"),
    (["--support", "cylinder"], "--support"),
    (["--support", "roller", "--roller-radius", "-0"], "--roller-radius"),
    (["--support", "roller", "--roller-radius", "nan"], "--roller-radius"),
    (["--support", "roller", "--roller-friction", "-1"], "--roller-friction"),
    (["--roller-radius", "10"], "--roller-radius"),
    (["--out", "FILE"], "--out"),
    (["--out", "UNDER"], "--out"),
    (["--out", ""], "--out"),
    # the model's domain (analytic.domain): the FE's part of it
    (["--span", "1e-6"], "--span"),  # a 1 nm span
    (["--span", "1.5", "--overhang", "1", "--w-max", "1"], "--span"),  # L/(n h) < 1
    (["--youngs-modulus", "1e-6"], "--youngs-modulus"),
    (["--pressure", "1e4"], "--pressure"),
    (["--configuration", "cantilever-tip", "--length", "0.5"], "--length"),
    # the penalties against the specimen (fem.bounds)
    (["--k-normal", "1e308"], "--k-normal"),
    (["--k-normal", "10"], "--k-normal"),
    (["--k-tangent", "1e308"], "--k-tangent"),
    (["--k-tangent", "1e-3"], "--k-tangent"),
    # what the mesh resolves: rollers and the nose (fem.bounds)
    (["--support", "roller", "--roller-radius", "1e-3"], "--roller-radius"),
    (["--support", "roller", "--roller-radius", "0.1"], "--roller-radius"),
    (["--support", "roller", "--roller-radius", "1000"], "--roller-radius"),
    (["--support", "roller", "--roller-radius", "1e308"], "--roller-radius"),
    (["--support", "roller", "--nose-radius", "1e-4"], "--nose-radius"),
    (["--support", "roller", "--nose-radius", "60"], "--nose-radius"),
    # bounded work (fem.bounds)
    (["--max-increment", "1e-5"], "--max-increment"),
    (["--max-increment", "5e-324"], "--max-increment"),
    (
        ["--configuration", "cantilever-uniform", "--length", "20", "--q-max", "0.01"]
        + ["--q-increment", "1e-9"],
        "--q-increment",
    ),
]


@pytest.mark.parametrize(("args", "name"), SOLVE)
def test_solve_refuses_bad_values_before_the_solve(args, name, tmp_path, blocker, capsys):
    p = paths(tmp_path, blocker)
    argv = ["solve", "--out", p["OUT"], *[p.get(a, a) for a in args]]
    assert_one_line(*run(argv, capsys), name)
    assert not (tmp_path / "out").exists()


MESH = [
    (["--element-length", "-1"], "element_length"),
    (["--refined-length", "5"], "refined_length"),
    (["--refinement-radius", "nan"], "refinement_radius"),
    (["--n-layers", "0"], "--n-layers"),
    (["--thickness", "1e-300"], "--thickness"),
    (["--out", "FILE"], "--out"),
    (["--out", "UNDER"], "--out"),
    (["--png", "UNDER"], "--png"),
    (["--png", "DIR"], "--png"),
    (["--png", "TXT"], "--png"),  # refused before meshing, not after
    (["--png", "BARE"], "--png"),  # no extension: pyvista wrote BARE.png
    (["--png", "UPPER"], "--png"),  # pyvista refused .PNG after meshing
    (["--png", "LINK"], "--png"),  # a link: the file named is written, never its target
    (["--png", ""], "--png"),
    (["--out", ""], "--out"),
    (["--span", "1e-6"], "--span"),
    (["--thickness", "10"], "--thickness"),
]


@pytest.mark.parametrize(("args", "name"), MESH)
def test_mesh_refuses_bad_values(args, name, tmp_path, blocker, capsys, monkeypatch):
    import meshes.io
    import meshes.stack

    def started(*args, **kwargs):
        raise _WorkStarted

    monkeypatch.setattr(meshes.stack, "build_stack", started)  # refused before, or it fails
    monkeypatch.setattr(meshes.io, "write_mesh", started)
    (tmp_path / "target.png").write_bytes(b"a picture")
    (tmp_path / "link.png").symlink_to(tmp_path / "target.png")
    p = {
        **paths(tmp_path, blocker),
        "DIR": str(tmp_path),
        "TXT": str(tmp_path / "x.txt"),
        "BARE": str(tmp_path / "x"),
        "UPPER": str(tmp_path / "x.PNG"),
        "LINK": str(tmp_path / "link.png"),
    }
    assert_one_line(*run(["mesh", *[p.get(a, a) for a in args]], capsys), name)
    assert (tmp_path / "target.png").read_bytes() == b"a picture"


VERIFY = [
    (["--cases-dir", "MISSING"], "--cases-dir"),
    (["--cases-dir", "EMPTY"], "--cases-dir"),
    (["--suite", "nightly"], "--suite"),
    (["--case", "nope"], "--case"),
    (["--case-index", "99"], "--case-index"),
    (["--case-index", "x"], "--case-index"),
    (["--out", "FILE"], "--out"),
    (["--out", "UNDER"], "--out"),
    (["--cache", "FILE"], "--cache"),
    (["--use-reference", "--reference-dir", "MISSING"], "--reference-dir"),
    (["--out", ""], "--out"),
    (["--cache", ""], "--cache"),
    (["--cases-dir", ""], "--cases-dir"),
    (["--reference-dir", ""], "--reference-dir"),
    (["--use-reference", "--store-reference"], "--store-reference"),  # it stored nothing
    (["--store-reference", "--reference-dir", "FILE"], "--reference-dir"),
]


@pytest.mark.parametrize(("args", "name"), VERIFY)
def test_verify_refuses_bad_options(args, name, tmp_path, blocker, capsys):
    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / "x.toml").write_text(GOOD)
    (tmp_path / "empty").mkdir()
    p = {
        **paths(tmp_path, blocker),
        "MISSING": str(tmp_path / "nonexistent"),
        "EMPTY": str(tmp_path / "empty"),
    }
    argv = ["verify", "--cases-dir", str(cases), "--out", p["OUT"], "--cache", str(tmp_path / "c")]
    assert_one_line(*run([*argv, *[p.get(a, a) for a in args]], capsys), name)
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize(("old", "new", "match"), BAD)
@pytest.mark.parametrize("mode", ["--list", "--use-reference"])
def test_verify_refuses_a_bad_case_file_before_any_solve(old, new, match, mode, tmp_path, capsys):
    import re

    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / "bad.toml").write_text(GOOD.replace(old, new, 1))
    code, err = run(
        ["verify", "--cases-dir", str(cases), "--out", str(tmp_path / "o"), mode], capsys
    )
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert str(cases / "bad.toml") in err and re.search(match, err), err


@pytest.mark.parametrize("command", ["mesh", "solve"])
def test_a_mesh_too_large_to_build_is_refused(command, tmp_path, capsys):
    argv = [command, "--element-length", "1e-5", "--n-layers", "800"]
    if command == "solve":
        argv += ["--out", str(tmp_path / "o")]
    assert_one_line(*run(argv, capsys), "element_length")


TOML_VALUES = st.one_of(
    st.sampled_from(
        ["nan", "inf", "-inf", "0", "-1", "1e300", "5e-324", "true", "false", '""', '"x"', "[]"]
    ),
    st.integers(-(10**6), 10**6).map(str),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.text(alphabet="ab./_- ", max_size=8).map(lambda t: '"' + t + '"'),
    st.lists(st.floats(-10, 10, allow_nan=False), max_size=3).map(
        lambda xs: "[" + ", ".join(map(repr, xs)) + "]"
    ),
    st.just("{ a = 1 }"),
)
GOOD_KEYS = [line.split(" = ")[0] for line in GOOD.splitlines() if " = " in line]


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(line=st.sampled_from(range(len(GOOD.splitlines()))), value=TOML_VALUES)
def test_any_value_of_any_key_loads_or_is_a_case_error(line, value, tmp_path):
    """Hypothesis over the case file: a key's value replaced by any TOML value either loads
    or is a one-line CaseError naming the file and the key; nothing else escapes."""
    from verify.cases.case_file import CaseError, load_case

    lines = GOOD.splitlines()
    if " = " not in lines[line]:
        return
    key = lines[line].split(" = ")[0]
    lines[line] = f"{key} = {value}"
    p = tmp_path / "fuzz.toml"
    p.write_text("\n".join(lines) + "\n")
    try:
        load_case(p)
    except CaseError as err:
        message = str(err)
        assert message.startswith(str(p)) and "\n" not in message, message
        assert key in message or "TOML" in message, (key, value, message)


class _WorkStarted(Exception):
    pass


@settings(
    max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    command=st.sampled_from(["solve", "mesh"]),
    option=st.sampled_from(
        [
            "--w-max",
            "--k-normal",
            "--k-tangent",
            "--max-increment",
            "--element-length",
            "--refined-length",
            "--thickness",
            "--span",
            "--overhang",
            "--pressure",
            "--friction",
        ]
    ),
    value=st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e300]),
)
def test_solve_and_mesh_any_float_is_refused_or_reaches_the_mesh(
    command, option, value, tmp_path, capsys, monkeypatch
):
    """Any float for any numeric option: exit 2 with one line, or the run starts (meshing,
    replaced here by a sentinel): never a traceback or a hang before it."""
    import meshes
    import meshes.io
    import meshes.stack

    def started(*args, **kwargs):
        raise _WorkStarted

    for module in (meshes, meshes.stack):
        monkeypatch.setattr(module, "build_stack", started)
    monkeypatch.setattr(meshes.io, "write_mesh", started)
    if command == "mesh" and option in ("--w-max", "--k-normal", "--k-tangent", "--max-increment"):
        return  # not options of mesh
    if command == "mesh" and option in ("--pressure", "--friction"):
        return
    argv = [command, option, repr(value)]
    if command == "solve":
        argv += ["--out", str(tmp_path / "o"), "--quiet"]
    try:
        code, err = run(argv, capsys)
    except _WorkStarted:
        return
    if code == 2:
        lines = [line for line in err.splitlines() if line.strip()]
        assert len(lines) == 1 and "Traceback" not in err, err
    else:
        pytest.fail(f"{argv}: exit {code} without starting: {err}")


# --- outputs that cannot be written: refused before the work, the option named ----------------
def bad_outputs(tmp: Path) -> dict[str, str]:
    """An --out the folder checks of old passed and the first write then failed on."""
    loop = tmp / "loop"
    loop.symlink_to(tmp / "loop2")
    (tmp / "loop2").symlink_to(loop)
    dangling = tmp / "dangling"
    dangling.symlink_to(tmp / "nowhere")
    return {
        "PROC": "/proc/layerjam-out",
        "LONG": str(tmp / ("a" * 300)),
        "LONG_UNDER": str(tmp / ("b" * 300) / "out"),
        "LOOP": str(loop),
        "LOOP_UNDER": str(loop / "out"),
        "DANGLING": str(dangling),
        "SYS": "/sys/layerjam/out",
    }


OUTPUT_COMMANDS = {
    "analytic": ["analytic", "--no-plot"],
    "mesh": ["mesh"],
    "solve": ["solve", "--quiet"],
    "verify": ["verify", "--use-reference"],
    "compare": ["compare", "--measured", "MEASURED", "--w-unit", "mm", "--f-unit", "N"],
}
OUTPUTS = [
    (command, option, value)
    for command in OUTPUT_COMMANDS
    for option in ("--out", *(("--png",) if command == "mesh" else ()))
    for value in ("PROC", "LONG", "LONG_UNDER", "LOOP", "LOOP_UNDER", "DANGLING", "SYS")
]


@pytest.mark.parametrize(("command", "option", "value"), OUTPUTS)
def test_an_output_that_cannot_be_written_is_refused_before_the_work(
    command, option, value, tmp_path, capsys, monkeypatch
):
    import meshes.io
    import meshes.stack

    def started(*args, **kwargs):
        raise _WorkStarted

    monkeypatch.setattr(meshes.stack, "build_stack", started)
    monkeypatch.setattr(meshes.io, "write_mesh", started)
    measured = tmp_path / "m.csv"
    measured.write_text("w,F\n0,0\n1,1\n2,2\n3,2.5\n2,1.5\n")
    argv = [measured.as_posix() if a == "MEASURED" else a for a in OUTPUT_COMMANDS[command]]
    target = bad_outputs(tmp_path)[value]
    argv += [option, target + ("/x.png" if option == "--png" and value != "DANGLING" else "")]
    if command == "mesh" and option == "--png":
        argv += ["--out", str(tmp_path / "mesh-out")]
    assert_one_line(*run(argv, capsys), option)
    assert not (tmp_path / "mesh-out").exists()  # the probe's folders are removed again


def test_the_probe_leaves_nothing_behind(tmp_path):
    from analytic.files import check_output_dir, check_output_file

    check_output_dir(tmp_path / "a" / "b" / "c")
    check_output_file(tmp_path / "d" / "e.png", "--png")
    (tmp_path / "f").mkdir()
    check_output_dir(tmp_path / "f")
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["f"]


def test_probes_of_one_folder_at_once_all_pass(tmp_path):
    """The ranks of an MPI run check one --out at once: one's probe removing the folder
    another's is about to write in must not fail that one (a folder made by one and used by
    another may stay, empty)."""
    from concurrent.futures import ThreadPoolExecutor

    from analytic.files import check_output_dir

    target = tmp_path / "shared" / "out"
    for _ in range(20):
        with ThreadPoolExecutor(4) as pool:
            list(pool.map(lambda _: check_output_dir(target), range(4)))
    assert not [p for p in tmp_path.rglob("*") if not p.is_dir()]


# --- hostile input files: one line naming the file, nothing read past a bound -------------------
def _fifo(path: Path) -> Path:
    import os

    os.mkfifo(path)
    return path


def hostile_case_files(tmp: Path) -> dict[str, tuple[Path, str]]:
    """Case files a schema check passes or that break the reader: (file, what the line says)."""
    deep = tmp / "deep.toml"
    deep.write_text(GOOD.replace('suites = ["quick"]', "suites = " + "[" * 100_000 + "]" * 100_000))
    long_name = tmp / "long.toml"
    long_name.write_text(GOOD.replace('name = "x"', f'name = "{"n" * 300}"'))
    return {
        "deep": (deep, "nested too deeply"),
        "long-name": (long_name, "at most 100 characters"),
        "fifo": (_fifo(tmp / "fifo.toml"), "not a regular file"),
        "folder": (tmp / "folder.toml", "folder"),
    }


@pytest.mark.parametrize("kind", ["deep", "long-name", "fifo", "folder"])
@pytest.mark.parametrize("mode", ["--list", "--use-reference"])
def test_verify_refuses_a_hostile_case_file(kind, mode, tmp_path, capsys):
    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / "folder.toml").mkdir()
    path, why = hostile_case_files(cases)[kind]
    for other in cases.iterdir():
        if other != path and other.suffix == ".toml":
            other.rename(other.with_suffix(".off"))
    code, err = run(
        ["verify", "--cases-dir", str(cases), "--out", str(tmp_path / "o"), mode], capsys
    )
    assert_one_line(code, err, str(path))
    assert why in err and not (tmp_path / "o").exists(), err


def comparison_file(tmp: Path, measured: Path, **replace: str) -> Path:
    text = (
        '[comparison]\nname = "c"\nclaim = "a claim"\nsuites = ["quick"]\n\n'
        f'[measured]\nfile = "{measured.as_posix()}"\nw_unit = "mm"\nf_unit = "N"\n\n'
        '[specimen]\npreset = "paper-n20"\n'
    )
    for old, new in replace.items():
        text = text.replace(old, new)
    path = tmp / "c.toml"
    path.write_text(text)
    return path


def hostile_measured(tmp: Path) -> dict[str, tuple[Path, str]]:
    rows = "0,0\n1,1\n2,2\n3,2.5\n2,1.5\n"
    cell = tmp / "cell.csv"
    cell.write_text("w_mm,F_N\n" + rows + '"' + "9" * 200_000 + '",1\n')
    comment = tmp / "comment.csv"
    comment.write_text("# " + "c" * 200_000 + "\nw_mm,F_N\n" + rows)
    return {
        "cell": (cell, "line 7"),
        "fifo": (_fifo(tmp / "fifo.csv"), "not a regular file"),
        "zero": (Path("/dev/zero"), "not a regular file"),
        "missing": (tmp / "none.csv", "no such file"),
    }, comment


@pytest.mark.parametrize("kind", ["cell", "fifo", "zero", "missing"])
@pytest.mark.parametrize("via", ["--measured", "--case"])
def test_compare_refuses_a_hostile_measured_curve(kind, via, tmp_path, capsys):
    files, _ = hostile_measured(tmp_path)
    path, why = files[kind]
    out = tmp_path / "o"
    if via == "--measured":
        argv = ["compare", "--measured", str(path), "--w-unit", "mm", "--f-unit", "N"]
    else:
        argv = ["compare", "--case", str(comparison_file(tmp_path, path))]
    code, err = run([*argv, "--out", str(out), "--no-plot"], capsys)
    assert_one_line(code, err, str(path))
    assert why in err and not out.exists(), err


def test_a_long_comment_in_a_measured_curve_is_read_and_kept_short(tmp_path):
    from verify.measured.curve import MAX_NOTE, read_measured

    _, comment = hostile_measured(tmp_path)
    curve = read_measured(comment)
    assert curve.w.size == 5 and all(len(n) <= MAX_NOTE for n in curve.notes)


@pytest.mark.parametrize(
    ("kind", "why"),
    [
        ("deep", "nested too deeply"),
        ("fifo", "not a regular file"),
        ("long-name", "at most 100 characters"),
        ("zero", "not a regular file"),
    ],
)
def test_compare_refuses_a_hostile_comparison_file(kind, why, tmp_path, capsys):
    measured = tmp_path / "m.csv"
    measured.write_text("w_mm,F_N\n0,0\n1,1\n2,2\n3,2.5\n2,1.5\n")
    if kind == "fifo":
        path = _fifo(tmp_path / "c.toml")
    elif kind == "zero":
        path = Path("/dev/zero")
    elif kind == "deep":
        path = comparison_file(tmp_path, measured, **{'["quick"]': "[" * 100_000 + "]" * 100_000})
    else:
        path = comparison_file(tmp_path, measured, **{'name = "c"': f'name = "{"n" * 300}"'})
    out = tmp_path / "o"
    code, err = run(["compare", "--case", str(path), "--out", str(out)], capsys)
    assert_one_line(code, err, str(path))
    assert why in err and not out.exists(), err


@pytest.mark.parametrize(
    ("option", "value"), [("--seed", "-1"), ("--seed", str(2**64)), ("--samples", "0")]
)
def test_compare_refuses_a_bad_seed_before_the_metrics(option, value, tmp_path, capsys):
    measured = tmp_path / "m.csv"
    measured.write_text("w_mm,F_N\n0,0\n1,1\n2,2\n3,2.5\n2,1.5\n")
    out = tmp_path / "o"
    argv = ["compare", "--measured", str(measured), "--scatter", "mu=normal:0.05"]
    assert_one_line(*run([*argv, option, value, "--out", str(out), "--no-plot"], capsys), option)
    assert not out.exists()


def test_a_bad_seed_in_a_comparison_file_is_named(tmp_path, capsys):
    measured = tmp_path / "m.csv"
    measured.write_text("w_mm,F_N\n0,0\n1,1\n2,2\n3,2.5\n2,1.5\n")
    path = comparison_file(
        tmp_path, measured, **{'suites = ["quick"]': 'suites = ["quick"]\nseed = -1'}
    )
    code, err = run(["compare", "--case", str(path), "--out", str(tmp_path / "o")], capsys)
    assert_one_line(code, err, "[comparison] seed")


# --- compare: implausible curves, options that would be unused, another specimen's FE ---------
MEASURED_ROWS = ["0,0", "1,1", "2,2", "3,2.5", "2,1.5"]


def compare_inputs(tmp: Path) -> dict[str, str]:
    """Measured curves a reader of old took as something else, and FE references."""
    files = {
        "OK": ["w_mm,F_N", *MEASURED_ROWS],
        "NEGATIVE": ["w_mm,F_N", "0,0", "1,-1", "2,-2", "3,-2.5", "2,-1.5"],
        "UNITS_ROW": ["Extension [mm],Load [N]", "(mm),(kN)", *MEASURED_ROWS],
        "HUGE": ["w_mm,F_N", "0,0", "1,1", "2,1e300", "3,2.5", "2,1.5"],
        "OVERFLOW": ["w_mm,F_kN", "0,0", "1,1", "2,1e306", "3,2.5", "2,1.5"],
        "W_OVERFLOW": ["w_m,F_N", "0,0", "1,1", "1e306,2", "2e306,2.5", "1e306,1.5"],
        "SPIKE": ["w_mm,F_N", "0,0", "1,1", "2,500", "3,2.5", "2,1.5"],
        "FLIPPED": ["w_mm,F_N", "0,0", "1,1", "2,2", "3,2.5", "2,-40"],
        "PAST_FE": ["w_mm,F_N", "0,0", "5,1", "10,2", "15,2.5", "10,1.5"],
    }
    paths = {}
    for key, lines in files.items():
        path = tmp / f"{key.lower()}.csv"
        path.write_text("\n".join(lines) + "\n")
        paths[key] = str(path)
    return paths | {
        "REF8": str(REPO / "reference" / "fig4b-n8"),
        "REF20": str(REPO / "reference" / "fig4b-n20"),
        "CANTILEVER": str(_cantilever_reference(tmp)),
    }


def _cantilever_reference(tmp: Path) -> Path:
    """A copy of the n = 20 reference whose record says it is a cantilever's (sealed again, as a
    whole entry of that configuration)."""
    import json
    import shutil

    from verify.store.fe_store import identity_of
    from verify.store.manifest import write_manifest

    folder = tmp / "cantilever-ref"
    shutil.copytree(REPO / "reference" / "fig4b-n20", folder)
    record = json.loads((folder / "fe_record.json").read_text())
    record["provenance"]["configuration"] = {"type": "cantilever-tip", "length": 50.0}
    (folder / "fe_record.json").write_text(json.dumps(record))
    write_manifest(folder, identity_of(record["provenance"]))
    return folder


COMPARE = [
    # implausible curves: the file and the line
    (["--measured", "NEGATIVE"], ["NEGATIVE", "not positive"]),
    (["--measured", "UNITS_ROW"], ["UNITS_ROW", "'Load [N]' states N", "(kN)"]),
    (["--measured", "HUGE"], ["HUGE", "line 4", "beyond the bound"]),
    (["--measured", "OVERFLOW"], ["OVERFLOW", "line 4", "overflows to infinity"]),
    (["--measured", "W_OVERFLOW"], ["W_OVERFLOW", "line 4", "overflows to infinity"]),
    (["--measured", "SPIKE"], ["SPIKE", "line 4", "spike"]),
    (["--measured", "FLIPPED"], ["FLIPPED", "line 6", "on unloading"]),
    (["--measured", "OK", "--at-w", "5"], ["--at-w", "outside the measured loading branch"]),
    (["--measured", "OK", "--fit", "mu", "--fit-w-max", "0.5"], ["--fit-w-max", "needs 3"]),
    # options that nothing would use
    (["--measured", "OK", "--fit-w-max", "2"], ["--fit-w-max", "only with --fit"]),
    (["--measured", "OK", "--bootstrap", "10"], ["--bootstrap", "only with --fit"]),
    (["--measured", "OK", "--samples", "10"], ["--samples", "only with --scatter"]),
    (["--measured", "OK", "--hypothesis", "clamped"], ["--hypothesis", "only with --fit"]),
    (["--measured", "OK", "--seed", "3"], ["--seed", "only with --scatter"]),
    (["--measured", "OK", "--fit", "mu", "--bootstrap", "0", "--seed", "3"], ["--seed"]),
    (["--measured", "OK", "--seed", "-1"], ["--seed", "[0, 2**63)"]),
    (["--measured", "OK", "--fit", ""], ["--fit", "no parameter"]),
    (["--measured", "OK", "--fit", ","], ["--fit", "no parameter"]),
    (["--measured", "OK", "--fit", "nu"], ["--fit", "cannot fit 'nu'"]),
    (["--measured", "OK", "--scatter", "mu=gauss:1"], ["--scatter", "normal:WIDTH"]),
    # another specimen's or configuration's FE result, or one that stops short
    (
        ["--measured", "OK", "--fe-reference", "REF8"],
        ["--fe-reference", "n_layers 8 in the reference, 20 in the compared"],
    ),
    (
        ["--measured", "OK", "--preset", "paper-n8", "--fe-reference", "REF20"],
        ["n_layers 20 in the reference, 8"],
    ),
    (
        ["--measured", "OK", "--pressure", "0.05", "--fe-reference", "REF20"],
        ["pressure 0.068 in the reference, 0.05"],
    ),
    (["--measured", "OK", "--fe-reference", "CANTILEVER"], ["--fe-reference", "cantilever-tip"]),
    (["--measured", "PAST_FE", "--fe-reference", "REF20"], ["--fe-reference", "stops at 8 mm"]),
    # work beyond the limit: the figure and the option
    (["--measured", "OK", "--scatter", "mu=normal:0.05", "--samples", "1000000"], ["--samples"]),
    (["--measured", "OK", "--scatter", "p=uniform:0.1", "--samples", "700000"], ["1.1e9"]),
]


@pytest.mark.parametrize(("args", "says"), COMPARE)
def test_compare_refuses_before_writing(args, says, tmp_path, capsys):
    """Exit 2, one line naming the file (and line) or the option, nothing written."""
    p = compare_inputs(tmp_path)
    out = tmp_path / "o"
    argv = ["compare", *[p.get(a, a) for a in args], "--out", str(out), "--no-plot"]
    code, err = run(argv, capsys)
    assert_one_line(code, err, p.get(says[0], says[0]))
    assert all(p.get(s, s) in err for s in says) and not out.exists(), err


COMPARISON_FILES = [
    ('f_unit = "N"', 'f_unit = "N"\nfe_reference = "fig4b-n8"', "[measured] fe_reference"),
    ('suites = ["quick"]', 'suites = ["quick"]\nseed = 3', "[comparison] seed: only with"),
    ('suites = ["quick"]', 'suites = ["quick"]\nhypothesis = "both"', "[comparison] hypothesis"),
    ('preset = "paper-n20"', 'preset = "paper-n20"\n\n[scatter]\nsamples = 10', "[scatter] samp"),
    ('preset = "paper-n20"', 'preset = "paper-n20"\n\n[fit]\nparameters = []', "[fit] param"),
    ('f_unit = "N"', 'f_unit = "N"\nat_w = [5.0]', "[measured] at_w: 5 mm is outside"),
    (
        'preset = "paper-n20"',
        'preset = "paper-n20"\n\n[scatter]\nmu = "normal:0.05"\nsamples = 1000000',
        "[scatter] samples: the bands would take about 1.6e9 model evaluations",
    ),
]


@pytest.mark.parametrize(("old", "new", "says"), COMPARISON_FILES)
def test_compare_refuses_a_comparison_file_before_writing(old, new, says, tmp_path, capsys):
    measured = Path(compare_inputs(tmp_path)["OK"])
    path = comparison_file(tmp_path, measured, **{old: new})
    out = tmp_path / "o"
    code, err = run(["compare", "--case", str(path), "--out", str(out), "--no-plot"], capsys)
    assert_one_line(code, err, str(path))
    assert says in err and not out.exists(), err


STORED = {
    "truncated": '{"name": "x", "status": "pa',
    "deep": "[" * 100_000 + "]" * 100_000,
    "not-a-record": "[1, 2]",
    "empty": "",
}


@pytest.mark.parametrize("kind", sorted(STORED))
def test_a_damaged_case_record_is_named_not_used(kind, tmp_path, capsys):
    """--report-only reads the stored case.json records: a damaged one is named, not used."""
    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / "x.toml").write_text(GOOD)
    record = tmp_path / "o" / "cases" / "x" / "case.json"
    record.parent.mkdir(parents=True)
    record.write_text(STORED[kind])
    argv = ["verify", "--cases-dir", str(cases), "--out", str(tmp_path / "o"), "--report-only"]
    code, err = run(argv, capsys)
    assert_one_line(code, err, str(record))
    assert not (tmp_path / "o" / "index.html").exists()


@pytest.mark.parametrize("kind", ["truncated", "deep"])
def test_a_damaged_fe_record_is_detected(kind, tmp_path):
    from verify.store.fe_store import RECORD, DamagedResult, load_fe

    (tmp_path / RECORD).write_text(STORED[kind])
    (tmp_path / "fe_curve.csv").write_text("w_mm,F_N,unloading\n0,0,0\n")
    with pytest.raises(DamagedResult, match="damaged"):
        load_fe(tmp_path)


# --- Ctrl-C and OS faults during the work: one line, nothing half-written -----------------------
@pytest.mark.parametrize("command", sorted(OUTPUT_COMMANDS))
def test_ctrl_c_is_one_line_and_130_for_every_command(command, tmp_path, capsys, monkeypatch):
    import importlib

    from verify.cli.dispatch import COMMANDS

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(importlib.import_module(COMMANDS[command][0]), "run", interrupted)
    code, err = run([command, "--out", str(tmp_path / "o")], capsys)
    assert code == 130 and err == f"layerjam {command}: interrupted\n", err


@pytest.mark.parametrize("fault", [KeyboardInterrupt, OSError(28, "No space left on device")])
def test_a_fault_during_a_write_leaves_no_temporary(fault, tmp_path, capsys, monkeypatch):
    """Ctrl-C or a full disk while a file is written: the old file is kept whole, no
    temporary is left, and the command says so in one line (130 or 1)."""
    import os

    out = tmp_path / "o"
    assert main(["analytic", "--no-plot", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()

    def replace(src, dst):
        raise fault

    monkeypatch.setattr(os, "replace", replace)
    code, err = run(["analytic", "--no-plot", "--out", str(out)], capsys)
    assert code == (130 if fault is KeyboardInterrupt else 1), err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    if fault is not KeyboardInterrupt:
        assert "events_clamped.csv: No space left on device" in err, err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


# --- the OS's faults in a real process: file-size limit, /dev/full, closed stdout, SIGINT -------


def _env(**extra: str) -> dict[str, str]:
    import os

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    return {**env, "PYTHONPATH": str(REPO), "MPLBACKEND": "Agg", **extra}


def _layerjam(*argv: str, limit: int | None = None, **kwargs):
    import resource
    import signal
    import subprocess
    import sys

    def file_size_limit() -> None:
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    kwargs.setdefault("env", _env())
    return subprocess.run(
        [sys.executable, "-m", "verify.cli", *argv],
        preexec_fn=file_size_limit,
        stdout=kwargs.pop("stdout", subprocess.PIPE),
        stderr=subprocess.PIPE,
        text=True,
        timeout=120,
        **kwargs,
    )


def _temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if ".tmp" in p.name or p.name.startswith(".probe")]


def test_a_file_size_limit_is_one_line_and_keeps_what_was_written(tmp_path):
    out = tmp_path / "o"
    run_ = _layerjam("analytic", "--out", str(out), limit=2000, cwd=tmp_path)
    assert run_.returncode == 1, run_.stderr
    assert run_.stderr.count("\n") == 1 and "Traceback" not in run_.stderr, run_.stderr
    assert f"cannot write {out}" in run_.stderr and "File too large" in run_.stderr
    assert not _temporaries(out)
    for written in out.glob("*.csv"):  # the files before the fault are whole
        assert written.read_text().endswith("\n")


@pytest.mark.parametrize("argv", [["analytic", "--no-plot"], ["verify", "--list"]])
def test_stdout_on_dev_full_is_one_line(argv, tmp_path):
    with open("/dev/full", "w") as full:
        run_ = _layerjam(*argv, "--out", str(tmp_path / "o"), stdout=full, cwd=REPO)
    assert run_.returncode == 1, run_.stderr
    message = f"layerjam {argv[0]}: error: cannot write the standard output: "
    assert run_.stderr == message + "No space left on device\n"


@pytest.mark.parametrize("argv", [["analytic", "--no-plot"], ["verify", "--list"]])
def test_a_closed_stdout_is_no_fault(argv, tmp_path):
    import subprocess
    import sys

    out = tmp_path / "o"
    script = " ".join([sys.executable, "-m", "verify.cli", *argv, "--out", str(out)]) + " >&-"
    run_ = subprocess.run(
        ["sh", "-c", script], capture_output=True, text=True, env=_env(), cwd=REPO, timeout=120
    )
    assert run_.returncode == 0 and run_.stderr == "", run_.stderr
    assert argv[0] != "analytic" or (out / "curve.csv").is_file()


def test_a_deleted_working_folder_is_refused_in_one_line(tmp_path):
    import subprocess
    import sys

    gone = tmp_path / "gone"
    gone.mkdir()
    command = f"cd {gone} && rmdir {gone} && {sys.executable} -m verify.cli analytic --out o"
    run_ = subprocess.run(
        ["sh", "-c", command], capture_output=True, text=True, env=_env(), timeout=120
    )
    assert run_.returncode == 2, run_.stderr
    assert run_.stderr.startswith("layerjam analytic: error: the working folder cannot be used")
    assert run_.stderr.count("\n") == 1, run_.stderr


def test_ctrl_c_during_a_solve_is_one_line_130_and_leaves_no_temporary(tmp_path):
    import signal
    import subprocess
    import sys

    out = tmp_path / "o"
    argv = ["solve", "--n-layers", "4", "--max-increment", "0.02", "--out", str(out)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "verify.cli", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=_env(),
        cwd=tmp_path,
    )
    assert proc.stdout is not None
    first = proc.stdout.readline()  # the first step's progress line
    proc.send_signal(signal.SIGINT)
    rest, err = proc.communicate(timeout=120)
    assert "step" in first, (first, err)
    assert proc.returncode == 130, err
    assert err.strip() == "layerjam solve: interrupted", err
    assert not out.exists() or not _temporaries(out)


# --- hypothesis over whole command lines ---------------------------------------------------------
def _options(command: str) -> list[str]:
    from verify.cli.dispatch import build_parser

    parser = build_parser(only=[command])
    sub = next(a for a in parser._actions if a.dest == "command")
    return sorted(s for s in sub.choices[command]._option_string_actions if s.startswith("--"))


ARG_VALUES = st.one_of(
    st.sampled_from(
        ["0", "-1", "1e309", "nan", "-inf", "5e-324", "", "-", "--", "=", ",", "a=b", "mu=", "x,y"]
    ),
    st.integers(-(10**20), 10**20).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(alphabet="abmuEphn=:,.-_/0123456789 ", max_size=12),
)


@st.composite
def command_lines(draw: st.DrawFn) -> list[str]:
    command = draw(st.sampled_from(sorted(OUTPUT_COMMANDS)))
    options = _options(command)
    words = [command]
    for _ in range(draw(st.integers(0, 4))):
        words.append(draw(st.sampled_from(options)))
        words += draw(st.lists(ARG_VALUES, max_size=2))
    return words


@settings(
    max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(argv=command_lines())
def test_any_command_line_exits_0_or_2_in_one_line_or_starts(argv, tmp_path, capsys, monkeypatch):
    """Any options of any command with any values: the run starts (replaced here by a
    sentinel), or exits 0 (--help, --list, --version) or 2 with one line, never a traceback."""
    import meshes
    import meshes.io
    import meshes.stack
    import verify.cli.analytic
    import verify.cli.compare
    import verify.cli.verify

    def started(*args, **kwargs):
        raise _WorkStarted

    monkeypatch.chdir(tmp_path)
    for module, name in (
        (meshes, "build_stack"),
        (meshes.stack, "build_stack"),
        (meshes.io, "write_mesh"),
        (verify.cli.analytic, "slip_sequence"),
        (verify.cli.analytic, "parameter_study"),
        (verify.cli.compare, "compare_measured"),
        (verify.cli.verify, "run_cases"),
        (verify.cli.verify, "read_records"),
    ):
        monkeypatch.setattr(module, name, started)
    if argv[0] == "solve" and "--out" not in argv:
        argv = [*argv, "--out", "o"]
    try:
        code, err = run(argv, capsys)
    except _WorkStarted:
        return
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in err, (argv, err)
    assert (code == 0 and not lines) or (code == 2 and len(lines) == 1), (argv, code, err)


@pytest.mark.parametrize("command", ["mesh", "solve"])
def test_a_file_size_limit_during_mesh_or_solve_is_one_line(command, tmp_path):
    """gmsh leaves a .msh cut short without a word and HDF5 crashes at exit after a failed
    write: the .msh's end is checked, the HDF5 file's size before it is written. (The limit
    is for layerjam's files: Open MPI's shared memory needs files of MBs, so PMIx keeps its
    store in a hash and Open MPI 5's single process uses no shared-memory transport.)"""
    out = tmp_path / "o"
    if command == "mesh":
        argv = ["mesh", "--element-length", "0.5"]
    else:
        small = ["--n-layers", "2", "--span", "20", "--overhang", "5", "--element-length", "2"]
        argv = ["solve", *small, "--w-max", "0.5", "--quiet"]
    env = _env(PMIX_MCA_gds="hash", OMPI_MCA_btl="self")
    run_ = _layerjam(*argv, "--out", str(out), limit=50_000, env=env)
    assert run_.returncode == 1, run_.stderr
    lines = run_.stderr.splitlines()
    assert len(lines) == 1 and f"cannot write {out}" in lines[0], run_.stderr
    assert not _temporaries(out)
    assert not (out / "run.json").exists() and not (out / "meta.json").exists()
