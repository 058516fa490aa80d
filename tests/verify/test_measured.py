"""Measured curves in (`verify.measured.curve`, `layerjam compare`): reading exports, the metrics'
fits on noisy curves, identification and bands from the CLI, and bad input (exit 2)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import analytic
from analytic import load_unload_cycle, preset
from verify.cli import main
from verify.measured.curve import (
    MeasuredError,
    knee,
    load_at,
    loop_energy,
    pre_slip_stiffness,
    read_measured,
    synthetic_export,
)
from verify.store.fe_store import load_fe

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "data" / "measured" / "synthetic-paper-n20.csv"
SPEC = preset("paper-n20")


def _cycle(spec=SPEC, points=300, noise=0.0, seed=0):
    cyc = load_unload_cycle(spec, 8.0, "clamped")
    wl = np.linspace(0.0, 8.0, points)
    wu = np.linspace(8.0, cyc.residual_deflection, points // 3)[1:]
    f = np.concatenate([cyc.loading(wl), cyc.unloading_load(wu)])
    f = f + np.random.default_rng(seed).normal(0.0, noise, f.size)
    return np.concatenate([wl, wu]), f, np.arange(f.size) >= wl.size


def _write(path, header, rows):
    path.write_text("\n".join(header + rows) + "\n")
    return path


def test_plain_csv_with_flag(tmp_path):
    w, f, unl = _cycle()
    rows = [f"{float(a)!r},{float(b)!r},{int(c)}" for a, b, c in zip(w, f, unl, strict=True)]
    m = read_measured(_write(tmp_path / "c.csv", ["w_mm,F_N,unloading"], rows))
    assert m.units == ("mm", "N") and m.w == pytest.approx(w) and m.force == pytest.approx(f)
    assert (m.unloading == unl).all()


def test_mts_export_units_row_and_split_at_peak(tmp_path):
    w, f, unl = _cycle()
    header = ['"Test:","x"', '"Date:","2026-01-01"', '"Time","Extension","Load"', "(s),(mm),(kN)"]
    rows = [
        f"{k * 0.1:.2f},{a:.6f},{b / 1000:.9f}" for k, (a, b) in enumerate(zip(w, f, strict=True))
    ]
    m = read_measured(_write(tmp_path / "m.csv", header, rows))
    assert m.units == ("mm", "kN") and m.columns == ("Extension", "Load")
    assert m.force == pytest.approx(f, abs=1e-5) and (m.unloading == unl).all()
    assert m.notes[0].startswith("Test:")


def test_instron_semicolon_inches_lbf_and_text_flags(tmp_path):
    w, f, unl = _cycle(points=60)
    header = ["Instron Bluehill", "Crosshead displacement [in];Load [lbf];Phase"]
    rows = [
        f"{a / 25.4:.8f};{b / 4.4482216152605:.8f};{'unload' if c else 'load'}"
        for a, b, c in zip(w, f, unl, strict=True)
    ]
    m = read_measured(_write(tmp_path / "i.txt", header, rows))
    assert m.units == ("in", "lbf")
    assert m.w == pytest.approx(w, abs=1e-6) and m.force == pytest.approx(f, abs=1e-6)
    assert (m.unloading == unl).all()


def test_units_from_options_and_conflicts(tmp_path):
    path = _write(tmp_path / "u.csv", ["deflection,force"], ["0,0", "0.001,1", "0.002,2"])
    with pytest.raises(MeasuredError, match="no unit for the deflection column.*--w-unit"):
        read_measured(path)
    m = read_measured(path, w_unit="m", f_unit="kN")
    assert m.w[-1] == pytest.approx(2.0) and m.force[-1] == pytest.approx(2000.0)
    with pytest.raises(MeasuredError, match="states mm, the option says m"):
        read_measured(_write(tmp_path / "v.csv", ["w_mm,F_N"], ["0,0", "1,1", "2,2"]), "m")
    headerless = _write(tmp_path / "h.csv", [], ["0 0", "1 1", "2 2", "1 0.5"])
    m = read_measured(headerless, "mm", "N")
    assert m.unloading.tolist() == [False, False, False, True]


@pytest.mark.parametrize(
    "lines, message",
    [
        (["w_mm,F_N", "a,b"], "no numeric rows"),
        (["Extension (mm),Load (kgf)", "0,0", "1,1", "2,2"], "unknown unit 'kgf'"),
        (["w_mm,F_N", "0,0", "1,nan", "2,2"], "line 3: NaN"),
        (["w_mm,F_N,unloading", "0,0,0", "2,1,0", "1,2,0", "0.5,0,1"], "line 4: w is not incr"),
        (["w_mm,F_N", "0,0", "1,1", "2,1", "1,0.5", "1.5,0.2"], "line 6: w increases on the unl"),
        (["w_mm,F_N", "0,0", "1,1", "x,2"], "line 4: not a row of numbers"),
        (["Time (s),Strain (%),Stress (MPa),Temp", "0,0,0,1", "1,1,1,1"], "no deflection"),
    ],
)
def test_bad_files(tmp_path, lines, message):
    path = _write(tmp_path / "bad.csv", lines, [])
    with pytest.raises(MeasuredError, match=message):
        read_measured(path)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--measured", "missing.csv"], "missing.csv: no such file"),
        (["--measured", "bad"], "no numeric rows"),
        (["--measured", "ok", "--w-unit", "ft"], "argument --w-unit: invalid choice"),
        (["--measured", "ok", "--scatter", "mu=gauss:1"], "normal:WIDTH"),
        (["--measured", "ok", "--fit", "nu"], "cannot fit 'nu'"),
        (["--measured", "ok", "--at-w", "200"], "--at-w must be a finite deflection"),
        (["--measured", "ok", "--fe-reference", "nowhere"], "--fe-reference: nowhere: no such"),
    ],
)
def test_cli_bad_input_exit_2_one_line(tmp_path, capsys, monkeypatch, extra, message):
    monkeypatch.chdir(tmp_path)
    _write(tmp_path / "bad", ["w_mm,F_N", "x,y"], [])
    _write(tmp_path / "ok", ["w_mm,F_N"], ["0,0", "1,3", "2,6", "3,7"])
    rc = main(["compare", *extra, "--out", str(tmp_path / "out"), "--no-plot"])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_metrics_on_a_noisy_model_curve_are_the_model():
    """sd 0.05 N noise on the clamped model: the fits give the model's values."""
    w, f, unl = _cycle(points=400, noise=0.05, seed=4)
    from verify.measured.curve import MeasuredCurve

    m = MeasuredCurve(w, f, unl)
    w0, f0, unl0 = _cycle(points=400)
    exact = knee(w0[~unl0], f0[~unl0])
    kn = knee(*m.loading)
    assert kn.load == pytest.approx(exact.load, rel=0.01)
    k = pre_slip_stiffness(*m.loading, 0.5 * kn.load)
    assert k == pytest.approx(analytic.jammed_stiffness(SPEC), rel=0.01)
    assert load_at(*m.loading, 6.0, 0.24) == pytest.approx(
        float(analytic.loading_curve(SPEC)(6.0)), abs=0.02
    )
    assert loop_energy(m) == pytest.approx(analytic.dissipated_energy(SPEC, 8.0), rel=0.01)


def test_shipped_file_is_the_fe_reference_with_noise():
    fe = load_fe(ROOT / "reference" / "fig4b-n20")
    text = synthetic_export(fe.w, fe.force, fe.unloading, "reference/fig4b-n20/fe_curve.csv")
    assert SHIPPED.read_text() == text
    m = read_measured(SHIPPED)
    assert m.units == ("mm", "kN") and m.w_max == 8.0
    assert np.std(m.force[~m.unloading] - np.interp(m.loading[0], *fe.loading)) == pytest.approx(
        0.02, rel=0.15
    )


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_compare_on_the_shipped_file(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(
        [
            "compare",
            "--measured",
            str(SHIPPED),
            "--preset",
            "paper-n20",
            "--fe-reference",
            str(ROOT / "reference" / "fig4b-n20"),
            "--fit",
            "mu",
            "--bootstrap",
            "50",
            "--scatter",
            "mu=normal:0.05",
            "p=uniform:0.1",
            "--samples",
            "2000",
            "--out",
            str(out),
        ]
    )
    text = capsys.readouterr().out
    assert rc == 0, text
    rows = {r["metric"]: r for r in _read(out / "metrics.csv")}
    assert float(rows["loop_energy"]["fe/measured"]) == pytest.approx(1.0, abs=0.005)
    assert float(rows["F_at_8mm"]["fe/measured"]) == pytest.approx(1.0, abs=0.005)
    assert float(rows["pre_slip_stiffness"]["clamped/measured"]) == pytest.approx(1.0, abs=0.01)
    fit = {r["hypothesis"]: r for r in _read(out / "fit.csv")}
    # FINDING: the clamped model fitted to the FE-made curve gives mu 5% above the true 0.55,
    # and the interval (noise only) does not cover it: the model is softer than the FE.
    mu = float(fit["clamped"]["friction"])
    assert mu / 0.55 - 1 == pytest.approx(0.050, abs=0.005)
    assert float(fit["clamped"]["friction_hi"]) < mu * 1.01
    assert (out / "compare.png").stat().st_size > 10_000
    assert (out / "bands.csv").is_file() and "| metric |" in (out / "metrics.md").read_text()


# --- plausibility: what a reader of old read as something else ---------------------------------
def test_noise_below_zero_and_a_matching_units_row_are_read(tmp_path):
    """Loads a little below zero near w = 0 (noise, a seating offset) and a units row that
    agrees with the header are a plausible curve."""
    header = ["Extension [mm],Load [N]", "(mm),(N)"]
    rows = ["0,-0.2", "1,1", "2,2", "3,2.5", "2,1.5", "1,-0.5"]
    m = read_measured(_write(tmp_path / "m.csv", header, rows))
    assert m.units == ("mm", "N") and m.force.min() == pytest.approx(-0.5)


@pytest.mark.parametrize(
    "header, rows, message",
    [
        (["w_mm,F_N"], ["0,0", "1,-1", "2,-2", "1,-1"], "loads of the loading branch are not pos"),
        (["w_mm,F_N"], ["0,0", "1,-0.5", "2,2", "3,3"], "line 3: F = -0.5 N on loading, below"),
        (["w_mm,F_N"], ["0,0", "1,1", "2,2", "1,2.5"], "line 5: F = 2.5 N on unloading"),
        (["w_mm,F_N"], ["0,0", "1,1", "2,1e7", "3,3"], "line 4: F = 1e+07 N is beyond"),
        (["w_mm,F_N"], ["0,0", "1,1", "1e4,2", "2e4,3"], "line 4: w = 10000 mm is beyond"),
        (["w_mm,F_N"], ["-2,0", "-1,1", "-0.5,2", "0,3"], "does not deflect"),
        (["w_mm,F_kN"], ["0,0", "1,1", "2,1e306", "3,3"], "line 4: F = 1e+306 kN overflows"),
        (["w_mm,F_N"], ["0,0", "1,1", "2,90", "3,3", "4,4"], "line 4: F = 90 N is an isolated"),
        # rows in reverse order: the unloading's end read as a loading from 5 mm
        (["w_mm,F_N"], ["5,0.1", "6,1", "8,3", "4,2", "0,0"], "line 2: the loading branch starts"),
        (["Load [N],w [mm]", "(kN),(mm)"], ["0,0", "1,1", "2,2"], "'Load [N]' states N in the h"),
        (["Load (lbf),w (mm)", "[N],[in]"], ["0,0", "1,1", "2,2"], "'Load (lbf)' states lbf"),
    ],
)
def test_an_implausible_curve_is_refused_naming_the_line(tmp_path, header, rows, message):
    import re

    with pytest.raises(MeasuredError, match=re.escape(message)):
        read_measured(_write(tmp_path / "bad.csv", header, rows))


def test_a_curve_of_too_many_rows_is_refused_before_it_is_parsed(tmp_path, monkeypatch):
    import verify.measured.curve as curve

    monkeypatch.setattr(curve, "MAX_ROWS", 10)
    monkeypatch.setattr(curve, "MAX_HEADER_LINES", 2)
    path = _write(tmp_path / "long.csv", ["w_mm,F_N"], [f"{k},{k}" for k in range(12)])
    with pytest.raises(MeasuredError, match="13 lines: a measured curve has at most 10 rows"):
        read_measured(path)
    path = _write(tmp_path / "rows.csv", ["w_mm,F_N"], [f"{k},{k}" for k in range(11)])
    with pytest.raises(MeasuredError, match="11 rows: at most 10"):
        read_measured(path)


def test_an_fe_reference_without_its_specimen_or_of_another_is_refused(tmp_path):
    """A stored result whose record does not state its specimen cannot be checked: refused;
    the shipped n = 20 reference passes for its own specimen only."""
    from verify.measured.comparison_file import check_fe_reference
    from verify.store.fe_store import save_fe

    reference = ROOT / "reference" / "fig4b-n20"
    check_fe_reference(reference, SPEC, "--fe-reference")
    with pytest.raises(ValueError, match=r"--fe-reference: .* another specimen: friction 0\.55"):
        check_fe_reference(reference, SPEC.with_(friction=0.5), "--fe-reference")
    save_fe(load_fe(reference), tmp_path, provenance={"who": "test"})
    with pytest.raises(ValueError, match="states no specimen"):
        check_fe_reference(tmp_path, SPEC, "--fe-reference")


# --- bounded work: estimated before it starts, refused beyond the limit, progress -------------
def test_a_fit_beyond_the_work_limit_is_refused_with_the_figure(tmp_path, capsys, monkeypatch):
    """1e6 rows with --fit mu and 200 refits would take 4.2e9 evaluations: refused before
    anything is written; here the limit is lowered to the figure of 300 rows instead."""
    import verify.measured.work as work

    w, f, unl = _cycle(points=240)  # 240 loading + 79 unloading rows
    rows = [f"{float(a)!r},{float(b)!r}" for a, b in zip(w, f, strict=True)]
    path = _write(tmp_path / "c.csv", ["w_mm,F_N"], rows)
    need = 2 * w.size * (work.FIT_EVALUATIONS + 200 * work.REFIT_EVALUATIONS)
    monkeypatch.setattr(work, "MAX_EVALUATIONS", need - 1)
    out = tmp_path / "out"
    argv = ["compare", "--measured", str(path), "--fit", "mu", "--out", str(out), "--no-plot"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("layerjam compare: error: --fit: the fit"), err
    assert f"({w.size} rows x 1 parameter(s) x (121 + 200 bootstrap refits x 10) x 2" in err
    assert not out.exists()
    monkeypatch.setattr(work, "MAX_EVALUATIONS", need)
    assert main([*argv, "--hypothesis", "clamped"]) == 0  # half of it


def test_the_estimate_counts_rows_parameters_refits_samples_and_hypotheses():
    from analytic.uncertainty import parse_scatter
    from verify.measured.comparison_file import Comparison
    from verify.measured.curve import MeasuredCurve
    from verify.measured.work import estimate

    w, f, unl = _cycle(points=300)
    meas = MeasuredCurve(w, f, unl)
    c = Comparison(Path("x"), SPEC, fit=("friction",), bootstrap=20, samples=1000)
    assert estimate(c, meas).fit == 2 * w.size * (121 + 20 * 10) and estimate(c, meas).bands == 0
    windowed = Comparison(Path("x"), SPEC, fit=("friction", "youngs_modulus"), fit_w_max=4.0)
    rows = int((w[~unl] <= 4.0).sum())
    assert estimate(windowed, meas).fit == 2 * rows * 2 * (121 + 200 * 10)
    bands = Comparison(Path("x"), SPEC, scatter=parse_scatter(["mu=normal:0.1"]), samples=1000)
    assert estimate(bands, meas).bands == 2 * 1000 * 401 * 2


class _Stream:
    def __init__(self, tty=False, broken=False):
        self.text, self.tty, self.broken = "", tty, broken

    def isatty(self):
        return self.tty

    def write(self, text):
        if self.broken:
            raise OSError(28, "No space left on device")
        self.text += text

    def flush(self):
        pass


def test_progress_is_silent_first_then_throttled_and_cleared():
    from verify.measured.work import Progress

    now = [0.0]
    log = _Stream()
    progress = Progress("refits", stream=lambda: log, clock=lambda: now[0])
    for k in range(1, 101):  # one a second
        now[0] = float(k)
        progress(k, 100)
    lines = log.text.splitlines()
    assert lines[0] == "layerjam compare: refits: 2/100 (2 s, about 98 s left)"
    assert len(lines) == 10 and lines[-1].startswith("layerjam compare: refits: 92/100")
    tty = _Stream(tty=True)
    progress = Progress("bands", stream=lambda: tty, clock=lambda: now[0])
    now[0] += 5
    progress(1, 2)
    progress.close()
    assert tty.text == "\rlayerjam compare: bands: 1/2 (5 s, about 5 s left)\x1b[K\r\x1b[K"
    full = _Stream(broken=True)
    progress = Progress("x", delay=0, stream=lambda: full, clock=lambda: now[0])
    progress(1, 2)  # a full disk under the standard error does not stop the work
    Progress("x", delay=0, stream=lambda: None)(1, 2)  # nor a closed one


def test_the_fit_and_the_bands_tell_their_progress_with_the_same_numbers(monkeypatch):
    import analytic.uncertainty as uncertainty
    from analytic import identify
    from analytic.uncertainty import bands, parse_scatter

    w, f, unl = _cycle(points=200, noise=0.05)
    told = []
    fit = identify(SPEC, w, f, unl, bootstrap=5, progress=lambda d, t: told.append((d, t)))
    assert told == [(k, 5) for k in range(1, 6)] and fit.bootstrap_samples == 5
    scatter = parse_scatter(["mu=normal:0.05", "p=uniform:0.1"])
    whole = bands(SPEC, scatter, 8.0, samples=500, seed=1)
    monkeypatch.setattr(uncertainty, "BLOCK", 500 * 7)  # blocks of 7 deflections
    told.clear()
    blocks = bands(SPEC, scatter, 8.0, samples=500, seed=1, progress=lambda d, t: told.append(d))
    assert told[:2] == [7, 14] and told[-1] == 401 and len(told) == 58
    assert np.array_equal(blocks.loading, whole.loading)
    assert np.array_equal(blocks.unloading, whole.unloading)
