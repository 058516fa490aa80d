"""Regenerate reference/*/slip_wmax.png from the stored slip_fields_wmax.csv.gz alone (no solve):
the slip along x per interface, every case on one scale shared by all stored cases.

Run from the checkout: MPLBACKEND=Agg .venv/bin/python scripts/regenerate-reference-slip-images.py,
then scripts/write-reference-manifests.py (the entries' manifests hold the images' sha256).
"""

from pathlib import Path

from fem.fields import read_fields_csv
from fem.images import SlipScale, plot_slip_profiles, slip_scale
from verify.store.fe_store import read_record

ref = Path("reference")
tables = {p.parent.name: read_fields_csv(p) for p in sorted(ref.glob("*/slip_fields_wmax.csv.gz"))}
vmax = slip_scale(list(tables.values()))
top = max(tables, key=lambda n: slip_scale([tables[n]]))
for name, table in tables.items():
    rec = read_record(ref / name)  # its schema checked
    spec = rec["provenance"]["specimen"]
    w = rec["meta"]["w_max"]
    plot_slip_profiles(
        table,
        ref / name / "slip_wmax.png",
        spec["span"],
        spec["overhang"],
        scale=SlipScale(
            vmax,
            note=f"rows on one scale shared by all {len(tables)} stored paper cases "
            f"(max |slip| {vmax:.3g} mm, in {top}); this case's own max "
            f"{slip_scale([table]):.3g} mm",
        ),
        title=f"{name}: n = {spec['n_layers']}, p = {spec['pressure'] * 1e3:g} kPa, "
        f"mu = {spec['friction']:g}, "
        f"L_h = {spec['overhang']:g} mm: interface slip at w_max = {w:g} mm (stored FE fields)",
    )
    print(name, f"{slip_scale([table]):.3g}")
print("vmax", vmax)
