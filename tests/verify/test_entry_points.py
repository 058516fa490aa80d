"""The ways in: `layerjam`, `python -m layerjam`, --help without the FE stack, --version, a
closed pipe, no library chatter."""

from __future__ import annotations

import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import layerjam
from verify.cli.dispatch import COMMANDS, build_parser, main

REPO = Path(__file__).resolve().parents[2]
LAYERJAM = Path(sys.executable).parent / "layerjam"
# what building a parser must not import (DOLFINx takes seconds, PETSc installs signal handlers)
HEAVY = ("dolfinx", "petsc4py", "gmsh", "ufl", "ffcx", "basix", "pyvista", "mpi4py")

HELP_SCRIPT = textwrap.dedent(
    """
    import json, sys

    from verify.cli import main

    try:
        code = main({argv!r})
    except SystemExit as exit_:
        code = exit_.code
    print(json.dumps({{"code": code, "loaded": sorted(m for m in {heavy!r} if m in sys.modules)}}))
    """
)


def _run(*args: str, cwd: Path = REPO, **kwargs: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        args, capture_output=True, text=True, cwd=cwd, timeout=300, check=False, **kwargs
    )


@pytest.mark.parametrize("argv", [["--help"], *([c, "--help"] for c in COMMANDS)])
def test_help_imports_no_fe_stack(argv):
    script = HELP_SCRIPT.format(argv=argv, heavy=HEAVY)
    run = _run(sys.executable, "-c", script)
    result = json.loads(run.stdout.strip().splitlines()[-1])
    assert result == {"code": 0, "loaded": []}, run.stderr


def test_top_level_help_imports_no_command_module():
    """`layerjam --help` needs only the one-line help of each command: not even numpy."""
    script = (
        "import sys; from verify.cli import main; main(['--help']); "
        "print([m for m in ('numpy', 'verify.cli.verify', 'analytic') if m in sys.modules])"
    )
    run = _run(sys.executable, "-c", script)
    assert run.stdout.strip().splitlines()[-1] == "[]", run.stderr


def test_every_command_parses_in_the_full_parser():
    """build_parser() without a selection (the README test's parser) has every command."""
    parser = build_parser()
    for name in COMMANDS:
        args = parser.parse_args([name, *_required(name)])
        assert args.command == name


def _required(name: str) -> list[str]:
    required = {"solve": ["--out", "run"], "compare": ["--measured", "m.csv"], "view": ["run"]}
    return required.get(name, [])


def test_verbose_before_or_after_the_command():
    parser = build_parser()
    assert parser.parse_args(["--verbose", "analytic"]).verbose_global
    assert parser.parse_args(["analytic", "--verbose"]).verbose
    assert not parser.parse_args(["analytic"]).verbose


def test_version_names_code_revision_and_fe_stack():
    run = _run(str(LAYERJAM), "--version")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0] == f"layerjam {layerjam.__version__}"
    fields = dict(line.split(" ", 1) for line in lines)
    assert set(fields) >= {"layerjam", "revision", "python", "DOLFINx", "PETSc"}
    assert len(fields["revision"].removesuffix("-dirty")) == 40  # a git checkout
    assert fields["DOLFINx"].startswith("0.")
    assert fields["PETSc"].split()[0].count(".") == 2  # the library, e.g. 3.18.5
    assert "unavailable" not in run.stdout


def test_python_m_layerjam_is_the_same_command():
    run = _run(sys.executable, "-m", "layerjam", "--version")
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[0] == f"layerjam {layerjam.__version__}"
    run = _run(sys.executable, "-m", "layerjam", "analytic", "--help")
    assert run.returncode == 0 and "usage: layerjam analytic" in run.stdout


def test_one_version():
    """pyproject reads the version from layerjam.__version__ (the installed metadata agrees)."""
    assert importlib.metadata.version("layerjam") == layerjam.__version__
    assert 'attr = "layerjam.__version__"' in (REPO / "pyproject.toml").read_text()


def test_main_returns_help_exit_code(capsys):
    assert main(["--help"]) == 0
    assert "COMMAND" in capsys.readouterr().out
    assert main(["no-such-command"]) == 2
    assert "invalid choice" in capsys.readouterr().err


def _env_without_display() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "LAYERJAM_VERBOSE")}


def _closed_pipe(*argv: str, cwd: Path = REPO) -> tuple[int, str]:
    """Run with stdout a pipe whose reader has gone before the first write (`| head -1`
    that has already exited): exit status and stderr."""
    proc = subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=cwd, env=_env_without_display()
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read().decode()
    return proc.wait(timeout=300), err


@pytest.mark.parametrize(
    "argv",
    [
        ["analytic", "--preset", "paper-n12", "--w-max", "8"],
        ["verify", "--suite", "paper", "--list"],
        ["--version"],  # PETSc initialised (petsc4py) before the write
        ["mesh", "--n-layers", "2", "--span", "20", "--overhang", "2"],  # DOLFINx and PETSc
    ],
    ids=["analytic", "verify-list", "version", "mesh"],
)
def test_closed_pipe_ends_quietly(tmp_path, argv):
    code, err = _closed_pipe(str(LAYERJAM), *argv, cwd=tmp_path if argv[0] == "analytic" else REPO)
    assert code in (0, 141), err
    for text in ("Traceback", "PETSC ERROR", "MPI_ABORT", "Exception ignored", "BrokenPipe"):
        assert text not in err


def test_closed_pipe_in_process(monkeypatch):
    """main() turns a BrokenPipeError into exit 141 (128 + SIGPIPE) without a traceback."""

    def broken(args: object) -> int:
        raise BrokenPipeError

    parser = build_parser(["analytic"])
    args = parser.parse_args(["analytic"])
    monkeypatch.setattr("verify.cli.dispatch.build_parser", lambda only=None: _Fixed(args, broken))
    dropped = []  # not the real one: it would point this process's stdout at /dev/null
    monkeypatch.setattr("verify.cli.guards.drop_stdout", lambda: dropped.append(True))
    assert main(["analytic"]) == 141
    assert dropped == [True]


class _Fixed:
    def __init__(self, args: object, run: object) -> None:
        self.args, self.run = args, run

    def parse_args(self, argv: object) -> object:
        self.args._run = self.run  # type: ignore[attr-defined]
        return self.args


def test_petsc_options_keep_a_users_choice(monkeypatch):
    from verify.cli.dispatch import no_petsc_signal_handlers

    monkeypatch.setenv("PETSC_OPTIONS", "-log_view")
    no_petsc_signal_handlers()
    assert os.environ["PETSC_OPTIONS"] == "-log_view -no_signal_handler"
    monkeypatch.setenv("PETSC_OPTIONS", "-no_signal_handler -log_view")
    no_petsc_signal_handlers()
    assert os.environ["PETSC_OPTIONS"] == "-no_signal_handler -log_view"


MESH = ["mesh", "--n-layers", "2", "--span", "20", "--overhang", "2"]


def _fresh_run(tmp_path: Path, *argv: str) -> str:
    """stdout and stderr of a run without DISPLAY and with an empty JIT cache (FFCx compiles
    the mesh's element on first use: the compiler's lines are what must stay out)."""
    env = {**_env_without_display(), "XDG_CACHE_HOME": str(tmp_path / "cache")}
    run = _run(str(LAYERJAM), *argv, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    return run.stdout + run.stderr


def test_no_escape_codes_or_compiler_lines(tmp_path):
    pytest.importorskip("pyvista")
    out = _fresh_run(tmp_path, *MESH, "--png", str(tmp_path / "x.png"))
    assert (tmp_path / "x.png").stat().st_size > 0
    assert "\x1b[" not in out
    assert "INFO" not in out
    assert "X server" not in out
    assert out.splitlines()[-1] == f"wrote {tmp_path / 'x.png'}"


@pytest.mark.parametrize("verbose", [True, False])
def test_verbose_lets_the_libraries_info_lines_through(verbose):
    """cffi logs each compiler line of FFCx's JIT at INFO on the root logger (DOLFINx 0.5;
    FFCx 0.9 keeps them in its own log), FFCx and UFL on theirs: with ``--verbose`` they are
    printed, without it not. Checked in a fresh interpreter, whose root logger has no handler
    yet, as the command's has not."""
    script = (
        f"import logging, verify.cli.dispatch as d; d.quiet_libraries(verbose={verbose!r}); "
        "root = logging.getLogger(); root.setLevel(logging.INFO); "  # as cffi does for a build
        "root.info('gcc -c x.c'); logging.getLogger('ffcx').info('compiling')"
    )
    run = _run(sys.executable, "-c", script, env=_env_without_display(), cwd=REPO)
    assert run.returncode == 0, run.stderr
    shown = "INFO:root:gcc -c x.c" in run.stderr and "INFO:ffcx:compiling" in run.stderr
    assert shown == verbose, run.stderr


def _installed_copy(tmp_path: Path) -> Path:
    """What `pip install .` (not editable) puts in site-packages: the packages, no cases/ or
    reference/. On PYTHONPATH it comes before the editable install's finder."""
    site = tmp_path / "site-packages"
    for package in ("layerjam", "analytic", "meshes", "fem", "verify"):
        shutil.copytree(
            REPO / package, site / package, ignore=shutil.ignore_patterns("__pycache__")
        )
    return site


def test_an_install_without_the_cases_says_where_they_are_expected(tmp_path):
    site = _installed_copy(tmp_path)
    out = str(tmp_path / "report")

    def verify(*argv: str) -> subprocess.CompletedProcess[str]:
        # from tmp_path: `python -c` puts the working folder first on sys.path
        script = "import sys, verify.cli; sys.exit(verify.cli.main(sys.argv[1:]))"
        env = {**os.environ, "PYTHONPATH": str(site)}
        return _run(sys.executable, "-c", script, "verify", *argv, env=env, cwd=tmp_path)

    run = verify("--suite", "quick", "--out", out)
    assert run.returncode == 2 and run.stdout == ""
    (line,) = run.stderr.splitlines()  # one line
    assert f"--cases-dir: no such folder: {site / 'cases'}" in line
    assert "not installed with the package" in line
    assert "--cases-dir <checkout>/cases" in line and "--reference-dir <checkout>/reference" in line
    assert "FAIL" not in line
    cases = ("--cases-dir", str(REPO / "cases"))
    run = verify("--suite", "paper", "--use-reference", "--out", out, *cases)
    assert run.returncode == 2
    assert f"--reference-dir: no such folder: {site / 'reference'}" in run.stderr
    assert "not installed with the package" in run.stderr
    # pointed at the checkout, as the message says: the suite runs (its first case here)
    reference = ("--reference-dir", str(REPO / "reference"))
    one = ("--case-index", "0")
    run = verify("--suite", "paper", "--use-reference", "--out", out, *cases, *reference, *one)
    assert run.returncode == 0, run.stdout + run.stderr
    from verify.cases.case_file import load_suite

    first = load_suite("paper", REPO / "cases")[0].name
    assert (tmp_path / "report" / "cases" / first / "case.json").is_file()


def test_a_folder_given_by_hand_keeps_the_short_message(tmp_path):
    from verify.cases.case_file import CaseError, load_suite

    with pytest.raises(CaseError) as err:
        load_suite("quick", tmp_path / "none")
    assert str(err.value) == f"--cases-dir: no such folder: {tmp_path / 'none'}"
