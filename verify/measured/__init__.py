"""Measured load-unload curves against the model and the FE.

- ``curve``           - reading test-machine exports (``read_measured``) and the estimators
- ``comparison_file`` - ``Comparison`` (what to compare) and its TOML file
- ``engine``          - ``compare_measured``: metrics, fit, bands, figure and record of one
- ``fe_refine``       - ``refine_friction``: the analytic mu refined on FE curves
- ``work``            - the fit's and bands' work: estimated, refused beyond a limit, progress
- ``runs``            - a suite's comparisons run into the report folder and read back
"""
