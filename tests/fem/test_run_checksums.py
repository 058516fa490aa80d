"""A run folder's checksums: run.json lists the sha256 of every file the run wrote and of its
own content, and ``layerjam view`` uses nothing that it does not vouch for."""

import argparse
import contextlib
import importlib.util
import io
import json
import shutil
import subprocess
import sys

import pytest

from analytic.files import sha256_of
from fem import cli
from fem.checksums import FILES, RECORD_HASH, RunRecordError, record_hash
from fem.output import RUN_RECORD, SCHEMA, read_run, write_run_record
from verify.cli.dispatch import main

needs_pyvista = pytest.mark.skipif(
    importlib.util.find_spec("pyvista") is None, reason="layerjam view needs pyvista"
)


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """Two layers, every step kept, with its slip images (about 4 s)."""
    out = tmp_path_factory.mktemp("sealed-run")
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    argv = ["--n-layers", "2", "--span", "20", "--overhang", "5", "--pressure", "0.0034"]
    argv += ["--w-max", "0.2", "--max-increment", "0.05", "--every", "1", "--images", "--quiet"]
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.run(parser.parse_args([*argv, "--out", str(out)])) == 0
    return out


@pytest.fixture
def run_dir(solved, tmp_path):
    """A copy of the run to damage."""
    return shutil.copytree(solved, tmp_path / "run")


def _flip(path, at=0.5):
    """One bit of the byte at the fraction ``at`` of the file changed."""
    data = bytearray(path.read_bytes())
    data[int(at * (len(data) - 1))] ^= 0x01
    path.write_bytes(bytes(data))


def _view(folder, tmp_path, capsys):
    """``layerjam view FOLDER --png``: its exit code and its lines on stderr."""
    code = main(["view", str(folder), "--png", str(tmp_path / "v.png")])
    return code, capsys.readouterr().err.strip().splitlines()


def test_the_record_lists_every_file_the_run_wrote_and_its_own_hash(solved):
    record = json.loads((solved / RUN_RECORD).read_text())
    on_disk = sorted(
        p.relative_to(solved).as_posix()
        for p in solved.rglob("*")
        if p.is_file() and p.name != RUN_RECORD
    )
    assert record["schema"] == SCHEMA == 3
    assert sorted(record[FILES]) == on_disk
    assert any(n.startswith("vtu/") for n in on_disk) and "slip_step0010.png" in on_disk
    assert all(record[FILES][n] == sha256_of(solved / n) for n in on_disk)
    assert record[RECORD_HASH] == record_hash(record)
    assert read_run(solved, reads=None)["steps"] == record["steps"]


@needs_pyvista
@pytest.mark.parametrize(
    "name", ["vtu/step0003.vtu", "curve.csv", "stack.pvd", "displacement.h5", "slip_step0020.png"]
)
def test_a_flipped_byte_in_a_file_of_the_run_is_named(run_dir, tmp_path, capsys, name):
    _flip(run_dir / name)
    code, err = _view(run_dir, tmp_path, capsys)
    assert code == 2 and len(err) == 1
    assert f"{run_dir / name}: damaged, not used" in err[0] and "sha256" in err[0]


@needs_pyvista
@pytest.mark.parametrize("at", [0.05, 0.5, 0.95])
def test_a_flipped_byte_in_run_json_is_named(run_dir, tmp_path, capsys, at):
    _flip(run_dir / RUN_RECORD, at)
    code, err = _view(run_dir, tmp_path, capsys)
    assert code == 2 and len(err) == 1
    assert f"{run_dir / RUN_RECORD}: damaged, not used" in err[0]


@needs_pyvista
def test_a_well_formed_edit_of_run_json_is_named(run_dir, tmp_path, capsys):
    path = run_dir / RUN_RECORD
    record = json.loads(path.read_text())
    record["specimen"]["friction"] *= 1.05  # valid JSON, of this schema, its hash left as it was
    path.write_text(json.dumps(record, indent=2))
    code, err = _view(run_dir, tmp_path, capsys)
    assert code == 2 and len(err) == 1
    assert f"{path}: damaged, not used: its content does not match its {RECORD_HASH}" in err[0]


@needs_pyvista
@pytest.mark.parametrize("name", ["vtu/step0002.vtu", "fields_step0001.csv", "stack.pvd"])
def test_a_removed_file_of_the_run_is_named(run_dir, tmp_path, capsys, name):
    (run_dir / name).unlink()
    code, err = _view(run_dir, tmp_path, capsys)
    assert code == 2 and len(err) == 1
    assert f"{run_dir / name}: damaged, not used: missing" in err[0]


@needs_pyvista
def test_a_run_without_its_record_is_not_a_whole_run(run_dir, tmp_path, capsys):
    (run_dir / RUN_RECORD).unlink()
    code, err = _view(run_dir, tmp_path, capsys)
    assert code == 2 and len(err) == 1
    assert err[0].endswith(
        f"{run_dir}: not a whole run: no run.json, the run was interrupted or this is not a "
        "run folder"
    )


@needs_pyvista
def test_a_step_the_record_does_not_list_is_not_read(run_dir, tmp_path, capsys):
    """A self-consistent record that leaves out a VTU its series names: the VTU is not read."""
    record = json.loads((run_dir / RUN_RECORD).read_text())
    names = [n for n in record[FILES] if n != "vtu/step0004.vtu"]
    write_run_record(run_dir, {k: v for k, v in record.items() if k != FILES}, names)
    code, err = _view(run_dir, tmp_path, capsys)
    assert code == 2 and len(err) == 1
    assert f"{run_dir / 'vtu/step0004.vtu'}: damaged, not used: not listed in" in err[0]


@needs_pyvista
def test_a_record_of_the_previous_schema_is_refused_solve_again(run_dir, tmp_path, capsys):
    path = run_dir / RUN_RECORD
    record = json.loads(path.read_text())
    old = {k: v for k, v in record.items() if k not in (FILES, RECORD_HASH)}
    path.write_text(json.dumps({**old, "schema": 2}, indent=2))
    code, err = _view(run_dir, tmp_path, capsys)
    assert code == 2 and len(err) == 1
    assert f"{path}: damaged, not used: schema 2, expected {SCHEMA}: solve again" in err[0]


@needs_pyvista
def test_the_untouched_run_is_viewed(run_dir, tmp_path):
    png = tmp_path / "whole.png"
    done = subprocess.run(
        [sys.executable, "-m", "verify.cli", "view", str(run_dir), "--png", str(png)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_stored_entry_is_not_made_of_a_changed_field_file(run_dir, tmp_path):
    """Copying the run's fields at w_max into a stored entry checks them first."""
    from verify.store.fe_store import peak_step, save_slip_fields

    fields = run_dir / f"fields_step{peak_step(read_run(run_dir)):04d}.csv"
    _flip(fields)
    with pytest.raises(RunRecordError, match=f"{fields}: damaged, not used"):
        save_slip_fields(run_dir, tmp_path / "entry")
    assert not (tmp_path / "entry").exists()
