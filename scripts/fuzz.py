"""A long fuzz run of the layerjam CLI: many hostile inputs, each outcome classified and counted.

Each trial runs ``python -m verify.cli ...`` in a folder of its own, with a HOME of its own and
a shared FEniCSx JIT cache (``XDG_CACHE_HOME``), in a process group that is killed at its time
limit. The inputs: generated ones (numbers a user can type, from NaN and subnormals to 1e308
and text, for the options of analytic, compare, mesh and solve; case files with one value
replaced by any TOML value; measured curves damaged one way or another), and a table of the
inputs the reliability review tried (geometry far outside the model, stored records edited,
files that are FIFOs or /dev/zero, outputs that cannot be written, a closed stdout). The tests'
fuzz table (``tests/verify/test_fuzz_cli.py``) runs in CI in under a minute; this runs for
``--budget`` seconds.

Outcomes: handled (exit 0 with a sane result, or an expected exit), refused clearly (exit 2
and one line naming the option or file), refused unclearly (another exit, several lines, or a
line that names neither), traceback, hang/timeout, wrong result (exit 0 where the input is
outside what the model or the data allow, without the warning it calls for (a measured curve
far off the model), or an output with NaN or blank values), writes
outside --out (a file changed in the trial's folder, its HOME or the checkout's reference/, but
the output, the cache and the JIT cache).

    .venv/bin/python scripts/fuzz.py --budget 540 --workers 2 --seed 1
"""

from __future__ import annotations

import argparse
import collections
import csv
import functools
import importlib.util
import json
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
JIT_CACHE = Path(tempfile.gettempdir()) / "layerjam-fuzz-jit-cache"
# outside every trial's folder (not /etc/fltk: other users' gmsh may rewrite it meanwhile;
# tests/verify/test_home.py checks it around one mesh and one solve)
WATCHED = (REPO / "reference",)
OUTCOMES = (
    "handled",
    "refused clearly",
    "refused unclearly",
    "traceback",
    "hang/timeout",
    "wrong result",
    "writes outside --out",
)
SHIPPED = REPO / "data" / "measured" / "synthetic-paper-n20.csv"
GOOD_CASE = """[case]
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
hypothesis = "clamped"
rtol = 0.05
"""
SMALL = ("--n-layers", "2", "--span", "20", "--overhang", "5", "--element-length", "2")


@dataclass(frozen=True)
class Trial:
    """One invocation: ``argv`` after ``layerjam`` ({tmp}: the trial's folder, {out}: its
    --out), the files written first, what a refusal must name (any of ``names``), whether
    exit 0 is wrong (``must_refuse``) or wrong without a warning line holding every text of
    ``warns``, the exits that are a handled outcome, the stdout."""

    kind: str
    argv: tuple[str, ...]
    names: tuple[str, ...] = ()
    files: tuple[tuple[str, bytes], ...] = ()
    fifos: tuple[str, ...] = ()
    must_refuse: bool = False
    warns: tuple[str, ...] = ()
    ok_codes: tuple[int, ...] = (0,)
    stdout: str = "pipe"  # pipe | full (/dev/full) | closed
    env: tuple[tuple[str, str], ...] = ()
    timeout: float = 60.0


@dataclass
class Result:
    trial: Trial
    outcome: str
    code: int | None
    seconds: float
    line: str = ""
    changed: list[str] = field(default_factory=list)


# --- values a user can type --------------------------------------------------------------------


def number(rng: random.Random) -> str:
    """A number-like text: special floats, extremes, random magnitudes, malformed text."""
    pick = rng.random()
    if pick < 0.3:
        return rng.choice(
            ["nan", "inf", "-inf", "0", "-0", "5e-324", "1e-300", "1e300", "1e308", "-1",
             "1e-6", "1e6", "abc", "", " 1", "1,2", "0x10", "1e", "--", "1_000", "٣"]
        )  # fmt: skip
    if pick < 0.8:
        return repr(rng.choice([-1, 1]) * 10 ** rng.uniform(-12, 12))
    return str(rng.randint(-(10**6), 10**7))


def toml_value(rng: random.Random) -> str:
    return rng.choice(
        [
            number(rng) if rng.random() < 0.5 else repr(10 ** rng.uniform(-9, 9)),
            "nan", "inf", "-inf", "true", '""', '"x"', "[]", "{ a = 1 }", "[1, 2]",
            '"' + "n" * rng.choice([1, 101, 300]) + '"', "[" * 50 + "]" * 50, "1979-05-27",
        ]
    )  # fmt: skip


# --- generated trials --------------------------------------------------------------------------

ANALYTIC_OPTIONS = (
    "--thickness", "--width", "--span", "--overhang", "--youngs-modulus", "--poisson-ratio",
    "--friction", "--pressure", "--n-layers", "--w-max", "--thickness-budget",
)  # fmt: skip
COMPARE_OPTIONS = ("--at-w", "--fit-w-max", "--bootstrap", "--samples", "--seed")
SOLVE_OPTIONS = (
    "--w-max", "--k-normal", "--k-tangent", "--max-increment", "--roller-radius",
    "--element-length", "--elements-per-layer", "--pressure", "--friction",
)  # fmt: skip


def analytic_trial(rng: random.Random) -> Trial:
    opts = rng.sample(ANALYTIC_OPTIONS, rng.randint(1, 3))
    argv = ["analytic", "--out", "{out}", *(["--no-plot"] if rng.random() < 0.8 else [])]
    for o in opts:
        argv += [f"{o}={number(rng)}"]
    return Trial("analytic: generated numbers", tuple(argv), tuple(opts), timeout=60)


def measured_text(rng: random.Random) -> tuple[str, bytes, bool]:
    """The shipped measured curve damaged one way: (what, bytes, whether exit 0 is wrong)."""
    lines = SHIPPED.read_text().splitlines()
    head, rows = lines[:6], lines[6:]

    def cells(f):
        out = []
        for r in rows:
            t, w, load = r.split(",")
            out.append(",".join(f(t, w, load)))
        return out

    how = rng.choice(
        [
            "negative loads", "loads x 1e300", "a nan cell", "an empty cell", "no header",
            "units row (N) for kN values", "rows reversed", "one row", "header only",
            "a 200000-character cell", "a NUL byte", "latin-1 bytes", "w negative",
            "duplicated rows", "an overflow to inf", "random cells",
        ]
    )  # fmt: skip
    bad = how in ("negative loads", "loads x 1e300", "w negative", "an overflow to inf")
    if how == "negative loads":
        body = cells(lambda t, w, f: (t, w, repr(-float(f))))
    elif how == "loads x 1e300":
        body = cells(lambda t, w, f: (t, w, repr(float(f) * 1e300)))
    elif how == "an overflow to inf":
        body = cells(lambda t, w, f: (t, w, "1e309" if rng.random() < 0.05 else f))
    elif how == "a nan cell":
        body = rows[:]
        body[rng.randrange(len(body))] = "1.0,nan,0.1"
    elif how == "an empty cell":
        body = rows[:]
        body[rng.randrange(len(body))] = "1.0,,0.1"
    elif how == "no header":
        head = head[:4]
        body = rows
    elif how == "units row (N) for kN values":
        head = [*head[:5], '"(s)","(mm)","(N)"']
        body = rows
    elif how == "rows reversed":
        body = rows[::-1]
    elif how == "one row":
        body = rows[:1]
    elif how == "header only":
        body = []
    elif how == "a 200000-character cell":
        body = [*rows[:10], "1," + "9" * 200_000 + ",1", *rows[10:]]
    elif how == "w negative":
        body = cells(lambda t, w, f: (t, repr(-float(w)), f))
    elif how == "duplicated rows":
        body = [r for r in rows for _ in range(2)]
    elif how == "random cells":
        body = cells(lambda t, w, f: (t, w, number(rng)) if rng.random() < 0.1 else (t, w, f))
    else:
        body = rows
    data = ("\n".join(head + body) + "\n").encode()
    if how == "a NUL byte":
        data = data[:400] + b"\0" + data[400:]
    if how == "latin-1 bytes":
        data = data.replace(b"Rate", "Rät€".encode("latin-1", "replace"))
    return how, data, bad


def compare_trial(rng: random.Random) -> Trial:
    how, data, bad = measured_text(rng)
    argv = ["compare", "--measured", "{tmp}/m.csv", "--preset", "paper-n20", "--out", "{out}"]
    argv += ["--no-plot"]
    opts = rng.sample(COMPARE_OPTIONS, rng.randint(0, 2))
    if "--fit-w-max" in opts or "--bootstrap" in opts or rng.random() < 0.3:
        argv += ["--fit", "mu"]
    for o in opts:
        argv += [f"{o}={number(rng) if o != '--at-w' else number(rng) + ',' + number(rng)}"]
    if "--samples" in opts or "--seed" in opts:
        argv += ["--scatter", "mu=normal:0.05"]
    # loads 1000x below the model, read as the file states: handled if a warning names it
    warns = ("warning:", "m.csv", "x below the model's", "the file states N")
    return Trial(
        f"compare: {how}",
        tuple(argv),
        ("m.csv", *opts),
        (("m.csv", data),),
        must_refuse=bad,
        warns=warns if how == "units row (N) for kN values" else (),
        timeout=60,
    )


def case_trial(rng: random.Random) -> Trial:
    lines = GOOD_CASE.splitlines()
    keyed = [i for i, line in enumerate(lines) if " = " in line]
    i = rng.choice(keyed)
    key = lines[i].split(" = ")[0]
    lines[i] = f"{key} = {toml_value(rng)}"
    mode = rng.choice(["--list", "--use-reference"])
    argv = ("verify", "--cases-dir", "{tmp}/cases", "--out", "{out}", "--cache", "{tmp}/cache")
    return Trial(
        f"verify {mode}: case file, {key} replaced",
        (*argv, mode),
        ("x.toml",),
        (("cases/x.toml", ("\n".join(lines) + "\n").encode()),),
        ok_codes=(0, 1),  # 1: the case "x" has no stored reference (reported, named)
        timeout=90,
    )


def solve_trial(rng: random.Random) -> Trial:
    command = rng.choice(["mesh", "solve"])
    o = rng.choice(SOLVE_OPTIONS if command == "solve" else SOLVE_OPTIONS[5:7])
    argv = [command, *SMALL, "--out", "{out}", f"{o}={number(rng)}"]
    if command == "solve":
        argv += ["--w-max", "0.3"] if o != "--w-max" else []
        argv += ["--support", "roller"] if o == "--roller-radius" else []
        argv += ["--quiet"]
    names = (o, o.lstrip("-").replace("-", "_"))
    return Trial(f"{command}: generated number", tuple(argv), names, ok_codes=(0,), timeout=60)


# --- the review's table ------------------------------------------------------------------------


def _edited_reference(change: str) -> tuple[tuple[str, bytes], ...]:
    src = REPO / "reference" / "fig4b-n20"
    files = {p.name: p.read_bytes() for p in src.iterdir() if p.is_file()}
    record = json.loads(files["fe_record.json"])
    if change == "onsets x1.05":
        record["slip_onset_mm"] = {k: v * 1.05 for k, v in record["slip_onset_mm"].items()}
    elif change == "onsets removed":
        record["slip_onset_mm"] = {}
    elif change == "newton_iterations = 1":
        record["meta"]["newton_iterations"] = 1
    elif change == "wall_time abc":
        record["meta"]["wall_time"] = "abc"
    files["fe_record.json"] = (json.dumps(record, indent=2) + "\n").encode()
    if change == "another case's entry":
        other = REPO / "reference" / "fig4b-n8"
        files = {p.name: p.read_bytes() for p in other.iterdir() if p.is_file()}
    return tuple((f"ref/{name}", data) for name, data in files.items())


def _rebuilt_reference(change: str) -> tuple[tuple[str, bytes], ...]:
    """A reference folder (``refdir/``) of ``index.json`` and the fig4b-n8 entry, whole and
    self-consistent but for ``change``: its manifest rewritten as another revision's, its
    index line removed, or no index."""
    src = REPO / "reference"
    files = {f"refdir/fig4b-n8/{p.name}": p.read_bytes() for p in (src / "fig4b-n8").iterdir()}
    index = json.loads((src / "index.json").read_text())
    if change == "an entry of another revision":
        manifest = json.loads(files["refdir/fig4b-n8/manifest.json"])
        manifest["revision"] = "0123abc"
        files["refdir/fig4b-n8/manifest.json"] = (json.dumps(manifest, indent=2) + "\n").encode()
    elif change == "its index line removed":
        del index["manifests"]["fig4b-n8/manifest.json"]
    if change != "no index":
        files["refdir/index.json"] = (json.dumps(index, indent=2) + "\n").encode()
    return tuple(files.items())


@functools.cache
def _run_files() -> tuple[tuple[str, bytes], ...]:
    """The files of one small ``layerjam solve`` run (solved once per fuzz run), as ``run/...``."""
    folder = Path(tempfile.mkdtemp(prefix="layerjam-fuzz-run-"))
    env = {**os.environ, "PYTHONPATH": str(REPO), "MPLBACKEND": "Agg"}
    env.update(XDG_CACHE_HOME=str(JIT_CACHE), OPENBLAS_NUM_THREADS="1")
    subprocess.run(
        [sys.executable, "-m", "verify.cli", "solve", *SMALL, "--w-max", "0.3", "--quiet",
         "--out", str(folder)],
        env=env, check=True, capture_output=True, timeout=300,
    )  # fmt: skip
    files = tuple(
        (f"run/{p.relative_to(folder).as_posix()}", p.read_bytes())
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    )
    shutil.rmtree(folder, ignore_errors=True)
    return files


def _damaged_run(change: str) -> tuple[tuple[str, bytes], ...]:
    """The run of ``_run_files`` with ``change``: a byte of a VTU flipped, run.json's friction
    edited, curve.csv removed, run.json removed."""
    files = dict(_run_files())
    if change == "a VTU byte flipped":
        name = next(n for n in files if n.endswith(".vtu"))
        data = bytearray(files[name])
        data[len(data) // 2] ^= 0x01
        files[name] = bytes(data)
    elif change == "run.json edited":
        record = json.loads(files["run/run.json"])
        record["specimen"]["friction"] = record["specimen"]["friction"] * 1.05
        files["run/run.json"] = (json.dumps(record, indent=2) + "\n").encode()
    elif change == "curve.csv removed":
        del files["run/curve.csv"]
    elif change == "run.json removed":
        del files["run/run.json"]
    return tuple(files.items())


def table() -> list[Trial]:
    """The inputs of the reliability review, one trial each."""
    out = ("--out", "{out}")
    na = ("--no-plot",)
    t = [
        Trial("domain: thickness 1e6", ("analytic", *out, *na, "--thickness", "1e6"),
              ("--thickness",), must_refuse=True),
        Trial("domain: span 1e-6", ("analytic", *out, *na, "--span", "1e-6"), ("--span", "--w-max"),
              must_refuse=True),
        Trial("domain: solve 1 nm span", ("solve", *out, "--span", "1e-6", "--quiet"),
              ("--span", "--w-max"), must_refuse=True, timeout=60),
        Trial("solve: roller radius 1e308", ("solve", *SMALL, *out, "--support", "roller",
              "--roller-radius", "1e308", "--quiet"), ("--roller-radius",), timeout=60),
        Trial("solve: roller radius 1e-3", ("solve", *SMALL, *out, "--support", "roller",
              "--roller-radius", "1e-3", "--w-max", "0.3", "--quiet"), ("--roller-radius",),
              must_refuse=True, timeout=60),
        Trial("bounded work: max increment 1e-5 to 8 mm", ("solve", *out, "--max-increment",
              "1e-5", "--quiet"), ("--max-increment",), must_refuse=True, timeout=60),
        Trial("unclear: k-normal 1e308", ("solve", *SMALL, *out, "--k-normal", "1e308",
              "--w-max", "0.3", "--quiet"), ("--k-normal",), timeout=60),
        Trial("unclear: youngs modulus 1e-6", ("solve", *SMALL, *out, "--youngs-modulus",
              "1e-6", "--w-max", "0.3", "--quiet"), ("--youngs-modulus",), timeout=60),
        Trial("unclear: pressure 1e4", ("solve", *SMALL, *out, "--pressure", "1e4", "--w-max",
              "0.3", "--quiet"), ("--pressure",), timeout=60),
        Trial("mesh --png x.txt", ("mesh", *SMALL, *out, "--png", "{tmp}/x.txt"), ("--png",)),
        Trial("mesh --png without extension", ("mesh", *SMALL, *out, "--png", "{tmp}/pic"),
              ("--png",), must_refuse=True),
        Trial("--out ''", ("analytic", *na, "--out", ""), ("--out",)),
        Trial("--out under /proc", ("analytic", *na, "--out", "/proc/layerjam"), ("--out",)),
        Trial("--out of 300 characters", ("analytic", *na, "--out", "{tmp}/" + "o" * 300),
              ("--out",)),
        Trial("stdout /dev/full", ("analytic", *out, *na), ("stdout", "/dev/full", "write"),
              ok_codes=(1,), stdout="full"),  # an OS fault: exit 1, one line
        Trial("stdout closed", ("analytic", *out, *na), ("stdout",), ok_codes=(0, 1),
              stdout="closed"),
        Trial("HOME=/dev/null", ("analytic", *out), env=(("HOME", "/dev/null"),)),
        Trial("seed -1", ("compare", "--measured", str(SHIPPED), "--preset", "paper-n20", *out,
              *na, "--scatter", "mu=normal:0.05", "--samples", "200", "--seed", "-1"),
              ("--seed",)),
        Trial("samples 1000000", ("compare", "--measured", str(SHIPPED), "--preset", "paper-n20",
              *out, *na, "--scatter", "mu=normal:0.05", "--samples", "1000000"), ("--samples",),
              timeout=60),
        Trial("at-w past the peak", ("compare", "--measured", str(SHIPPED), "--preset",
              "paper-n20", *out, *na, "--at-w", "4,30"), ("--at-w",), must_refuse=True),
        Trial("fe-reference of the 8-layer case for n = 20", ("compare", "--measured",
              str(SHIPPED), "--preset", "paper-n20", *out, *na, "--fe-reference",
              str(REPO / "reference" / "fig4b-n8")), ("--fe-reference",), must_refuse=True),
        Trial("FIFO as the measured curve", ("compare", "--measured", "{tmp}/fifo.csv",
              "--preset", "paper-n20", *out, *na), ("fifo.csv",), fifos=("fifo.csv",)),
        Trial("/dev/zero as the measured curve", ("compare", "--measured", "/dev/zero",
              "--preset", "paper-n20", *out, *na), ("/dev/zero",)),
        Trial("FIFO as a case file", ("verify", "--cases-dir", "{tmp}/cases", *out, "--list"),
              ("x.toml",), fifos=("cases/x.toml",)),
        Trial("deep TOML", ("verify", "--cases-dir", "{tmp}/cases", *out, "--list"), ("x.toml",),
              (("cases/x.toml", GOOD_CASE.replace('suites = ["quick"]', "suites = "
               + "[" * 100_000 + "]" * 100_000).encode()),)),
        Trial("300-character case name", ("verify", "--cases-dir", "{tmp}/cases", *out, "--list"),
              ("x.toml",), (("cases/x.toml", GOOD_CASE.replace('"x"', '"' + "n" * 300 + '"',
               1).encode()),)),
        Trial("store-reference into --reference-dir", ("verify", "--suite", "quick", "--case",
              "quick-n4-cycle", *out, "--cache", "{tmp}/cache", "--store-reference",
              "--reference-dir", "{tmp}/refdir", "--use-reference"), ("--store-reference",
              "--reference-dir")),
    ]  # fmt: skip
    for change in ("onsets x1.05", "onsets removed", "newton_iterations = 1", "wall_time abc",
                   "another case's entry"):  # fmt: skip
        t.append(
            Trial(
                f"compare --fe-reference: record {change}",
                (
                    "compare",
                    "--measured",
                    str(SHIPPED),
                    "--preset",
                    "paper-n20",
                    *out,
                    *na,
                    "--fe-reference",
                    "{tmp}/ref",
                ),  # fmt: skip
                ("ref/", "--fe-reference"),  # the file, or the option for another specimen
                _edited_reference(change),
                must_refuse=change == "another case's entry",  # of the 8-layer specimen
            )
        )
    for change in ("an entry of another revision", "its index line removed", "no index"):
        t.append(
            Trial(
                f"verify --use-reference: {change}",
                ("verify", "--suite", "paper", "--case", "fig4b-n8", "--use-reference",
                 "--reference-dir", "{tmp}/refdir", *out),
                ("damaged",),
                _rebuilt_reference(change),
                must_refuse=True,
                ok_codes=(1,),  # the case fails naming the file; the report is written
            )
        )  # fmt: skip
    if importlib.util.find_spec("pyvista") is not None:
        for change in ("a VTU byte flipped", "run.json edited", "curve.csv removed",
                       "run.json removed"):  # fmt: skip
            t.append(
                Trial(
                    f"view: a run folder, {change}",
                    ("view", "{tmp}/run", "--png", "{tmp}/view.png"),
                    ("run/", "/run:"),
                    _damaged_run(change),
                    must_refuse=True,
                    timeout=120,
                )
            )
    return t


def trials(rng: random.Random) -> Iterator[Trial]:
    """The table first, then generated trials without end (the budget stops them)."""
    yield from table()
    makers = [(analytic_trial, 0.35), (compare_trial, 0.3), (case_trial, 0.27), (solve_trial, 0.08)]
    while True:
        r, acc = rng.random(), 0.0
        for make, weight in makers:
            acc += weight
            if r < acc:
                yield make(rng)
                break


# --- running and classifying -------------------------------------------------------------------


def snapshot(folders: list[Path], skip: list[Path]) -> dict[str, tuple[int, int]]:
    found = {}
    for folder in folders:
        if not folder.is_dir():
            continue
        for p in folder.rglob("*"):
            if any(p == s or s in p.parents for s in skip):
                continue
            try:
                st = p.lstat()
            except OSError:
                continue
            found[str(p)] = (st.st_mtime_ns, st.st_size)
    return found


# metrics a measured curve has no value of (the model's slip point, the curve against itself):
# NaN in the measured column and its ratios for the undamaged curve too
NOT_MEASURED = ("first_slip_load_2F0", "first_slip_deflection_w0", "curve_rms")


def sane(trial: Trial, out: Path) -> bool:
    """Whether the CSVs an exit 0 wrote hold finite numbers, no blank cells (where checked)."""
    for name in ("curve.csv", "metrics.csv"):
        path = out / name
        if not path.is_file():
            continue
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                for key, cell in row.items():
                    if name == "metrics.csv" and key in ("note", "unit"):
                        continue
                    if name == "metrics.csv" and "measured" in (key or ""):
                        if row.get("metric") in NOT_MEASURED:
                            continue
                    if cell is None or cell.strip() == "":
                        return False
                    try:
                        if not math.isfinite(float(cell)):
                            return False
                    except ValueError:
                        pass  # text columns
    return True


def run_trial(trial: Trial) -> Result:
    tmp = Path(tempfile.mkdtemp(prefix="layerjam-fuzz-"))
    home = tmp / "home"
    home.mkdir()
    for name, data in trial.files:
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_bytes(data)
    for name in trial.fifos:
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        os.mkfifo(tmp / name)
    out = tmp / "out"
    argv = [a.replace("{tmp}", str(tmp)).replace("{out}", str(out)) for a in trial.argv]
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.update(PYTHONPATH=str(REPO), MPLBACKEND="Agg", HOME=str(home))
    env.update(XDG_CACHE_HOME=str(JIT_CACHE), OMPI_ALLOW_RUN_AS_ROOT="1")
    env.update(OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OPENBLAS_NUM_THREADS="1")
    env.pop("MPLCONFIGDIR", None)
    env.update(dict(trial.env))
    allowed = [out, tmp / "cache", tmp / "refdir", *[tmp / n for n, _ in trial.files]]
    allowed += [tmp / n for n in trial.fifos]
    allowed += [Path(v) for o, v in zip(argv, argv[1:], strict=False) if o == "--png" and v]
    before = snapshot([tmp, *WATCHED], allowed)
    stdout: int | object = subprocess.PIPE
    full = None
    if trial.stdout == "full":
        full = open("/dev/full", "w")  # noqa: SIM115
        stdout = full

    def closed_stdout() -> None:
        if trial.stdout == "closed":
            os.close(1)

    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "verify.cli", *argv],
        cwd=tmp,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=stdout,  # type: ignore[arg-type]
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: killed whole at the limit
        preexec_fn=closed_stdout,  # noqa: PLW1509
    )
    timed_out = False
    try:
        _, err = proc.communicate(timeout=trial.timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        os.killpg(proc.pid, signal.SIGKILL)
        _, err = proc.communicate()
    finally:
        if full is not None:
            full.close()
    seconds = time.perf_counter() - t0
    after = snapshot([tmp, *WATCHED], allowed)
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    lines = [line for line in (err or "").splitlines() if line.strip()]
    code = None if timed_out else proc.returncode
    if timed_out:
        outcome = "hang/timeout"
    elif "Traceback (most recent call last)" in (err or ""):
        outcome = "traceback"
    elif changed:
        outcome = "writes outside --out"
    elif code == 0:
        # a warning that names the cause accounts for the blanks it causes (a model's pre-slip
        # stiffness has no points below half a knee load 1000x too small)
        warned = any(all(w in x for w in trial.warns) for x in lines) if trial.warns else False
        wrong = trial.must_refuse or (not warned and (bool(trial.warns) or not sane(trial, out)))
        outcome = "wrong result" if wrong else "handled"
    elif (
        code == 2
        and len(lines) == 1
        and (not trial.names or any(n in lines[0] for n in trial.names))
    ):
        outcome = "refused clearly"
    elif code in trial.ok_codes:
        outcome = "handled"
    else:
        outcome = "refused unclearly"
    line = next((x for x in reversed(lines) if "Error" in x), lines[-1] if lines else "")
    shutil.rmtree(tmp, ignore_errors=True)
    return Result(trial, outcome, code, seconds, line[:200], changed[:3])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--budget", type=float, default=540.0, help="seconds of trials")
    parser.add_argument("--workers", type=int, default=2, help="trials at once")
    parser.add_argument("--seed", type=int, default=1, help="seed of the generated inputs")
    parser.add_argument("--json", type=Path, help="also write every result to this file")
    parser.add_argument("--examples", type=int, default=6, help="examples shown per outcome")
    args = parser.parse_args(argv)
    rng = random.Random(args.seed)
    JIT_CACHE.mkdir(exist_ok=True)
    results: list[Result] = []
    t0 = time.perf_counter()
    source = trials(rng)
    with ThreadPoolExecutor(args.workers) as pool:
        running: set[Future[Result]] = set()
        while True:
            while len(running) < args.workers and time.perf_counter() - t0 < args.budget:
                running.add(pool.submit(run_trial, next(source)))
            if not running:
                break
            done, running = wait(running, return_when=FIRST_COMPLETED)
            results += [f.result() for f in done]
    counts = collections.Counter(r.outcome for r in results)
    wall = time.perf_counter() - t0
    print(f"{len(results)} trials in {wall:.0f} s ({args.workers} at once, seed {args.seed})")
    for outcome in OUTCOMES:
        print(f"  {outcome:<22} {counts.get(outcome, 0):5d}")
    kinds = collections.Counter((r.trial.kind.split(":")[0], r.outcome) for r in results)
    print("by kind:")
    for (kind, outcome), n in sorted(kinds.items()):
        print(f"  {kind:<40} {outcome:<22} {n:5d}")
    for outcome in OUTCOMES[2:]:
        shown = [r for r in results if r.outcome == outcome][: args.examples]
        if shown:
            print(f"{outcome}:")
        for r in shown:
            cmd = " ".join(a if len(a) < 60 else a[:57] + "..." for a in r.trial.argv)
            print(f"  [{r.trial.kind}] exit {r.code}, {r.seconds:.1f} s: {cmd}")
            print(f"      {r.line or r.changed}")
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                [
                    {"kind": r.trial.kind, "argv": list(r.trial.argv), "outcome": r.outcome,
                     "code": r.code, "seconds": r.seconds, "line": r.line, "changed": r.changed}
                    for r in results
                ],
                indent=1,
            )
        )  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
