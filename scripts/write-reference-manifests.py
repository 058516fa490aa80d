"""Write the manifests of the stored references from their present bytes (no solve): every
paper case's ``reference/<case>/manifest.json`` (``verify.store.fe_store.seal_fe``: its record's
checksums and its case's inputs checked first), the stored studies' ``reference/rollers/`` and
``reference/vacuum_models/manifest.json`` (``verify.studies.roller_files.seal``,
``vacuum_files.seal``: their records' checksums checked first, the revision their records name)
and the strategy comparison's ``reference/strategy_agreement.manifest.json``
(``verify.report.strategies.seal_strategies``, with the revision of the commit that last wrote
its CSV), and last the reference folder's ``index.json`` (``verify.store.reference_index``: the
sha256 of each manifest written). Only manifests and the index are written: the data files keep
their bytes.

Run from the checkout after storing or redrawing a stored file by hand (``--store-reference``
writes the FE entries' manifests itself):

    .venv/bin/python scripts/write-reference-manifests.py
"""

import subprocess
import sys
from pathlib import Path

from verify.cases.case_file import load_suite
from verify.report.strategies import CSV_NAME, MANIFEST_NAME, seal_strategies
from verify.store.fe_store import RECORD, DamagedResult, seal_fe
from verify.store.integrity import DamagedFile
from verify.store.manifest import MANIFEST, specimen_hash
from verify.store.reference_index import update_index
from verify.studies import roller_files, vacuum_files

ref = Path("reference")
failed = 0
sealed: list[str] = []  # the manifests written, relative to ref: the index's lines
for case in load_suite("paper"):
    folder = ref / case.name
    if not (folder / RECORD).is_file():
        continue
    try:
        print(seal_fe(folder, case.name, specimen_hash(case.inputs())))
        sealed.append(f"{case.name}/{MANIFEST}")
    except DamagedResult as err:
        print(f"not sealed: {err}", file=sys.stderr)
        failed += 1
for study in (roller_files, vacuum_files):
    folder = ref / study.FOLDER
    if not (folder / study.JSON_NAME).is_file():
        continue
    try:
        print(study.seal(folder))
        sealed.append(f"{study.FOLDER}/{MANIFEST}")
    except (OSError, ValueError, DamagedFile) as err:
        print(f"not sealed: {folder}: {err}", file=sys.stderr)
        failed += 1
if (ref / CSV_NAME).is_file():
    last = subprocess.run(
        ["git", "log", "-1", "--format=%H", "--", str(ref / CSV_NAME)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    print(seal_strategies(ref, last or "unknown"))
    sealed.append(MANIFEST_NAME)
print(update_index(ref, sealed))
sys.exit(1 if failed else 0)
