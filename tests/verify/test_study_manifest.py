"""The stored roller and vacuum studies (reference/rollers, reference/vacuum_models) carry a
manifest like the FE references': the study's name, the hash of its inputs, the revision and
every file's sha256, written last by the study's writer and checked on every read; a study it
does not vouch for is named and never shown."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import pytest

from verify.report.rollers import markdown_rollers
from verify.report.vacuum import markdown_vacuum
from verify.store.integrity import Damaged, StoredStudy
from verify.store.manifest import MANIFEST, check_manifest
from verify.studies import roller_files, vacuum_files
from verify.studies.study_files import inputs_hash

REFERENCE = Path(__file__).resolve().parents[2] / "reference"
STUDIES = {"rollers": (roller_files, markdown_rollers), "vacuum": (vacuum_files, markdown_vacuum)}


@pytest.fixture(params=sorted(STUDIES))
def study(request, tmp_path):
    """A copy of a stored study's folder, its module and its report section."""
    module, section = STUDIES[request.param]
    folder = tmp_path / module.FOLDER
    shutil.copytree(REFERENCE / module.FOLDER, folder)
    return folder, module, section


def _record(folder, module):
    return json.loads((folder / module.JSON_NAME).read_text())


@pytest.mark.parametrize("module", [roller_files, vacuum_files], ids=["rollers", "vacuum"])
def test_the_stored_study_has_its_manifest(module):
    """Its case is the study's name, its inputs hash the record's and its revision the
    record's; every file of the folder is listed."""
    folder = REFERENCE / module.FOLDER
    found = check_manifest(folder, module.FOLDER)
    record = _record(folder, module)
    assert found.identity.specimen == inputs_hash(record, module.INPUTS)
    assert found.identity.revision == record["revision"]
    assert set(found.files) == {p.name for p in folder.iterdir()} - {MANIFEST}
    assert isinstance(module.read_study(folder), StoredStudy)


def _no_manifest(folder, module):
    (folder / MANIFEST).unlink()


def _extra_file(folder, module):
    (folder / "notes.csv").write_text("a\n1\n")


def _one_bit(folder, module):
    path = folder / module.CSV_NAME
    data = bytearray(path.read_bytes())
    data[60] ^= 0x01
    path.write_bytes(bytes(data))


def _other_inputs(folder, module):
    """The record's settings edited, its checksums whole: the manifest is of other inputs."""
    path = folder / module.JSON_NAME
    record = _record(folder, module)
    record["settings"]["quadrature_degree"] = 2
    path.write_text(json.dumps(record))
    m = json.loads((folder / MANIFEST).read_text())
    m["files"][module.JSON_NAME] = "sha256:" + hashlib.sha256(path.read_bytes()).hexdigest()
    (folder / MANIFEST).write_text(json.dumps(m))


def _other_case(folder, module):
    m = json.loads((folder / MANIFEST).read_text())
    m["case"] = "fig4b-n20"
    (folder / MANIFEST).write_text(json.dumps(m))


def _other_revision(folder, module):
    m = json.loads((folder / MANIFEST).read_text())
    m["revision"] = "0" * 40
    (folder / MANIFEST).write_text(json.dumps(m))


@pytest.mark.parametrize(
    ("tamper", "named", "why"),
    [
        (_no_manifest, MANIFEST, "no manifest"),
        (_extra_file, "notes.csv", "not in the manifest"),
        (_one_bit, "CSV_NAME", "sha256 differs from the manifest"),
        (_other_inputs, MANIFEST, "other inputs"),
        (_other_case, MANIFEST, "the entry of case 'fig4b-n20'"),
        (_other_revision, MANIFEST, "revision 0000"),
    ],
)
def test_a_study_its_manifest_does_not_vouch_for_is_named_and_not_shown(study, tamper, named, why):
    folder, module, section = study
    tamper(folder, module)
    found = module.read_study(folder)
    name = module.CSV_NAME if named == "CSV_NAME" else named
    assert isinstance(found, Damaged) and found.name == name and why in found.reason, found
    md = "\n".join(section(found))
    assert f"{name} (reference/{module.FOLDER}) is damaged and not used" in md
    assert "|" not in md  # no table


def test_a_manifest_without_its_data_is_damaged_not_absent(study):
    folder, module, _ = study
    (folder / module.CSV_NAME).unlink()
    found = module.read_study(folder)
    assert isinstance(found, Damaged) and found.name == module.CSV_NAME
    assert "missing" in found.reason


def test_sealing_is_reproducible_and_checks_the_record_first(study, tmp_path):
    """Sealed again from its present bytes, a stored study gets the same manifest; a data file
    its record's checksum does not hold is refused."""
    folder, module, _ = study
    out = tmp_path / "again" / module.FOLDER
    found = module.read_study(folder)
    assert isinstance(found, StoredStudy)
    shutil.copytree(folder, out)
    (out / MANIFEST).unlink()
    module.seal(out)
    assert (out / MANIFEST).read_bytes() == (folder / MANIFEST).read_bytes()
    (out / module.CSV_NAME).write_text((out / module.CSV_NAME).read_text() + "\n")
    with pytest.raises(ValueError, match="sha256 is not the one its record holds"):
        module.seal(out)
