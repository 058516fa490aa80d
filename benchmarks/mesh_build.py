"""Time building paper-size stack meshes (serial): `python benchmarks/mesh_build.py`."""

from __future__ import annotations

import time

from analytic.specimen import preset
from meshes import Resolution, build_stack, mesh_summary

CASES = {
    "default (Q2, 1/layer, 1 mm)": Resolution(),
    "Q2, 2/layer, 0.25 mm": Resolution(elements_per_layer=2, element_length=0.25),
    "paper's Abaqus size (h/2 = 0.05 mm), Q1": Resolution(
        elements_per_layer=2, element_length=0.05, refinement_radius=0.0, order=1
    ),
}


def main() -> None:
    specimen = preset("paper-n20")
    for label, resolution in CASES.items():
        start = time.perf_counter()
        stack = build_stack(specimen, resolution)
        seconds = time.perf_counter() - start
        s = mesh_summary(stack)
        print(
            f"{label:42s} {s['cells']:7d} cells {s['nodes']:7d} nodes "
            f"{s['dofs_vector_q2']:8d} Q2 DOFs  {seconds:5.2f} s"
        )


if __name__ == "__main__":
    main()
