"""What verify writes and reads back: files, FE curves, records and where results come from.

- ``io``         - CSV and JSON files that pandas and people read, written atomically
- ``plots``      - matplotlib figures of load-deflection curves (PNG, off-screen)
- ``format``     - ``number``: how a number is shown in a table
- ``integrity``  - checksums, ``DamagedFile`` / ``Damaged``, ``Found``, ``StoredStudy``
- ``manifest``   - an entry's manifest: its case, inputs hash, code revision, every file's sha256
- ``fe_store``   - FE curves on disk (run cache and reference/), checked by their manifest
- ``records``    - the per-case record (``cases/<name>/case.json``): ``CaseRecord``
- ``provenance`` - inputs, software versions, code revision, the FE code's fingerprint
"""
