"""The analytical model of Caruso et al. 2023 (mm, N, MPa): closed forms, derivation, curves.

Imports nothing from FEniCSx, gmsh or the other layerjam packages.
"""

from .closed_form import (
    ClosedFormError,
    critical_loads,
    critical_points,
    deflection_increments,
    deflection_increments_published,
    first_slip_deflection,
    first_slip_load,
)
from .curve import (
    Cycle,
    LoadCurve,
    deflection_at,
    dissipated_energy,
    load_at,
    load_unload_cycle,
    loading_curve,
    work_input,
    work_returned,
)
from .design import (
    DesignPoint,
    design_for_thickness,
    jammed_stiffness,
    parameter_study,
    slipped_count,
    stiffness_ratio,
    unjammed_stiffness,
)
from .identify import Identification, IdentificationError, identify
from .scaling import ShapeCurve, scales, shape
from .slip import HYPOTHESES, Hypothesis, SlipEvent, SlipSequence, interface_shear, slip_sequence
from .specimen import PRESETS, Specimen, SpecimenError, preset
from .uncertainty import Bands, Scatter, ScatterError, bands, parse_scatter

__all__ = [
    "Bands",
    "Identification",
    "IdentificationError",
    "Scatter",
    "ScatterError",
    "ShapeCurve",
    "bands",
    "identify",
    "parse_scatter",
    "scales",
    "shape",
    "HYPOTHESES",
    "PRESETS",
    "ClosedFormError",
    "Cycle",
    "DesignPoint",
    "Hypothesis",
    "LoadCurve",
    "SlipEvent",
    "SlipSequence",
    "Specimen",
    "SpecimenError",
    "critical_loads",
    "critical_points",
    "deflection_at",
    "deflection_increments",
    "deflection_increments_published",
    "design_for_thickness",
    "dissipated_energy",
    "first_slip_deflection",
    "first_slip_load",
    "interface_shear",
    "jammed_stiffness",
    "load_at",
    "load_unload_cycle",
    "loading_curve",
    "parameter_study",
    "preset",
    "slip_sequence",
    "slipped_count",
    "stiffness_ratio",
    "unjammed_stiffness",
    "work_input",
    "work_returned",
]
