# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
# ---

# %% [markdown]
# # Designing a stack: layers, thickness and vacuum
#
# Section 5.5 of Caruso et al. 2023 turns the model into a design tool: for an ankle
# orthosis the stack should be as soft as possible when unjammed and as stiff as possible
# when jammed. This demo asks three questions of the model (`analytic.design`):
#
# 1. How does the ratio of jammed to unjammed stiffness depend on the number of layers?
# 2. With a fixed total thickness, what do thinner and more layers buy, and what not?
# 3. How do the vacuum pressure and the friction set the slip loads and the energy a
#    load-unload cycle dissipates (Fig. 4c, e, f)? The stored FE references at 24, 48 and
#    68 kPa are set beside the model.
#
# **Units**: mm, N, MPa throughout (energies in N mm = mJ, stiffnesses in N/mm).
#
# Run it as `python demo/demo_design.py [OUTPUT_FOLDER]`; the figures go to
# `OUTPUT_FOLDER`, else to `$LAYERJAM_DEMO_OUT`, else to `demo-out/`.

# %%
import json
import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

import analytic  # noqa: E402

if len(sys.argv) > 1 and not sys.argv[1].startswith("-"):
    out = Path(sys.argv[1])
else:
    out = Path(os.environ.get("LAYERJAM_DEMO_OUT", "demo-out"))
out.mkdir(parents=True, exist_ok=True)
ROOT = Path(__file__).resolve().parents[1] if "__file__" in globals() else Path.cwd().parent
COLOUR = {"clamped": "tab:blue", "ss": "tab:red"}
LABEL = {"clamped": "clamped (paper)", "ss": "simply supported (predecessor)"}
figures: dict[str, object] = {}  # the numbers this demo states, written to a JSON file
base = analytic.preset("paper-n20")

# %% [markdown]
# ## Jammed against unjammed
#
# Jammed, the stack bends as one beam of height $nh$, with the pre-slip stiffness
# (Eqs. 2-3)
#
# $$K_{jammed} = \frac{48 \bar E}{L^3} \frac{b (nh)^3}{12};$$
#
# unjammed (no vacuum, no friction), the $n$ sheets bend each on its own,
#
# $$K_{unjammed} = \frac{48 \bar E}{L^3} \frac{n b h^3}{12},$$
#
# so the ratio is $n^2$: it depends on nothing but the number of layers.

# %%
n_values = np.array([2, 4, 8, 12, 16, 20, 40, 60, 100, 200])
ratios = np.array([analytic.stiffness_ratio(base.with_(n_layers=int(n))) for n in n_values])
print(pd.DataFrame({"n": n_values, "K_jammed / K_unjammed": ratios}).to_string(index=False))
figures["stiffness_ratio_n20"] = float(ratios[n_values == 20][0])

# %% [markdown]
# ## A thickness budget
#
# Section 5.5's example: a stack 10 mm thick made of 0.1 mm sheets has 100 layers and a
# stiffness ratio of $10^4$. `analytic.design_for_thickness` fits as many layers of a given
# thickness into the budget as it holds. For a fixed total thickness $H = nh$, Eqs. 8 and
# 12 read
#
# $$2F_0 = \frac{4 \mu p b H}{3}, \qquad w_0 = \frac{\mu p L^3}{3 \bar E H^2},$$
#
# and the jammed stiffness is $48 \bar E b H^3 / (12 L^3)$: none of them depends on how the
# budget is split. Thinner sheets make the *unjammed* stack softer, and that alone raises
# the ratio. How much load the jammed stack takes before it softens is set by the budget,
# the vacuum and the friction, not by the number of layers.

# %%
budget = 10.0  # [mm]
designs = [analytic.design_for_thickness(budget, base, thickness=h) for h in (0.5, 0.2, 0.1, 0.05)]
design_table = pd.DataFrame([d.as_dict() for d in designs])
design_table.insert(1, "thickness", [0.5, 0.2, 0.1, 0.05])
print(design_table.to_string(index=False, float_format="{:.4g}".format))
paper_example = analytic.design_for_thickness(budget, base)
n_example, ratio_example = paper_example.n_layers, paper_example.stiffness_ratio
print(f"0.1 mm sheets in {budget:g} mm: n = {n_example}, stiffness ratio {ratio_example:.4g}")
figures["budget_10mm_n_layers"] = paper_example.n_layers
figures["budget_10mm_stiffness_ratio"] = paper_example.stiffness_ratio
figures["budget_10mm_first_slip_loads_N"] = [d.first_slip_load for d in designs]

# %%
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
n_line = np.geomspace(2, 200, 50)
ax1.loglog(n_line, n_line**2, color="0.6", lw=3, alpha=0.5, label="$n^2$")
ax1.loglog(n_values, ratios, "o", color="tab:blue", label="analytic.stiffness_ratio")
ax1.annotate(
    f"paper's example:\n{paper_example.n_layers} x 0.1 mm",
    (100, 1e4),
    xytext=(-90, 10),
    textcoords="offset points",
    arrowprops={"arrowstyle": "->"},
)
ax1.set_xlabel("number of layers $n$")
ax1.set_ylabel("$K_{jammed} / K_{unjammed}$")
ax1.set_title("stiffness ratio")
ax1.grid(alpha=0.3, which="both")
ax1.legend()
h_values = budget / np.arange(10, 201, 10)  # even n, sheets that fill the budget exactly
budget_designs = [analytic.design_for_thickness(budget, base, thickness=h) for h in h_values]
ax2.semilogx(
    h_values,
    [d.stiffness_ratio for d in budget_designs],
    color="tab:blue",
    label="stiffness ratio (left)",
)
ax2.set_xlabel("sheet thickness $h$ [mm] (10 mm budget)")
ax2.set_ylabel("$K_{jammed} / K_{unjammed}$", color="tab:blue")
ax2.set_yscale("log")
ax2b = ax2.twinx()
ax2b.semilogx(
    h_values,
    [d.first_slip_load for d in budget_designs],
    "--",
    color="tab:orange",
    label="first slip load $2F_0$ (right)",
)
ax2b.set_ylabel("first slip load $2F_0$ [N]", color="tab:orange")
ax2b.set_ylim(0, 1.5 * designs[0].first_slip_load)
ax2.set_title("a 10 mm budget split into n sheets")
ax2.grid(alpha=0.3, which="both")
lines = ax2.get_lines() + ax2b.get_lines()
ax2.legend(lines, [ln.get_label() for ln in lines], loc="lower left", fontsize=8)
fig.tight_layout()
fig.savefig(out / "design_stiffness_ratio.png", dpi=120)
plt.close(fig)

# %% [markdown]
# ## Vacuum and friction
#
# Only the product $\mu p$ enters Eqs. 8-15: every slip load scales with it, every slip
# deflection too, and the pre-slip stiffness not at all (Section 5.2). So the vacuum, which
# can be set on command by a regulator, tunes the stack like the friction would.
# `analytic.parameter_study` returns one row per value with the first slip, the loads at
# given deflections and the hysteresis energy of a cycle to 8 mm, for both hypotheses.
#
# The paper finds the energy "almost linear" in $p$ and $\mu$ (Sections 5.2, 5.3). In the
# model it is concave at a fixed peak deflection: as $\mu p$ grows the slips come later, and
# fewer of them happen before 8 mm. The FE references of Fig. 4c/e (stored in
# `reference/`) show the same trend.

# %%
pressures = np.linspace(0.01, 0.1, 19)
study = pd.DataFrame(analytic.parameter_study(base, "pressure", list(pressures)))
print(
    study[
        [
            "pressure_kPa",
            "first_slip_load_N",
            "load_at_8mm_clamped_N",
            "energy_clamped_Nmm",
            "energy_ss_Nmm",
        ]
    ]
    .iloc[::3]
    .to_string(index=False, float_format="{:.4g}".format)
)


def loop_area(w: np.ndarray, f: np.ndarray) -> float:
    """The work of the load around a load-unload loop, the trapezoid rule [N mm]."""
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(w)))


fe_cases = {0.024: "fig4c-n20-p24", 0.048: "fig4c-n20-p48", 0.068: "fig4b-n20"}
fe_energy = {}
for p, name in fe_cases.items():
    curve = pd.read_csv(ROOT / "reference" / name / "fe_curve.csv")
    fe_energy[p] = loop_area(curve.w_mm.to_numpy(), curve.F_N.to_numpy())
paper = pd.DataFrame(analytic.parameter_study(base, "pressure", list(fe_cases)))
paper["energy_FE_Nmm"] = list(fe_energy.values())
print("\nthe paper's pressures (Fig. 4e), n = 20, cycle to 8 mm:")
print(
    paper[["pressure_kPa", "energy_clamped_Nmm", "energy_ss_Nmm", "energy_FE_Nmm"]].to_string(
        index=False, float_format="{:.4g}".format
    )
)
for col in ("energy_clamped_Nmm", "energy_ss_Nmm", "energy_FE_Nmm"):
    gain = paper[col].iloc[1] / paper[col].iloc[0]
    print(f"{col}: 24 -> 48 kPa multiplies the energy by {gain:.3f} (p by 2)")
    source = col.removeprefix("energy_").removesuffix("_Nmm")
    figures[f"energy_gain_24_to_48kPa_{source}"] = float(gain)

# %%
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
kpa = study.pressure_kPa
for tag in ("clamped", "ss"):
    load = study[f"load_at_8mm_{tag}_N"]
    ax1.plot(kpa, load, color=COLOUR[tag], label=f"F at 8 mm, {LABEL[tag]}")
    ax2.plot(kpa, study[f"energy_{tag}_Nmm"], color=COLOUR[tag], label=LABEL[tag])
ax1.plot(kpa, study.first_slip_load_N, "k--", label="first slip $2F_0$ (Eq. 8)")
ax1.set_xlabel("vacuum $p$ [kPa]")
ax1.set_ylabel("total load $F$ [N]")
ax1.set_title("n = 20: loads scale with $\\mu p$")
ax1.grid(alpha=0.3)
ax1.legend(fontsize=8)
ax2.plot(1000 * np.array(list(fe_energy)), list(fe_energy.values()), "ks", label="FE (reference/)")
e68 = float(paper.energy_clamped_Nmm.iloc[-1])  # the model at 68 kPa
ax2.plot(kpa, e68 * kpa / 68.0, ":", color="0.5", label="linear through the model at 68 kPa")
ax2.set_xlabel("vacuum $p$ [kPa]")
ax2.set_ylabel("hysteresis energy, cycle to 8 mm [N mm]")
ax2.set_title("n = 20: energy is concave in $p$")
ax2.grid(alpha=0.3)
ax2.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out / "design_vacuum.png", dpi=120)
plt.close(fig)

# %% [markdown]
# ## What this demo printed
#
# The numbers stated above, written to `demo_design.json` in the output folder (the test of
# this demo reads them).

# %%
(out / "demo_design.json").write_text(json.dumps(figures, indent=1) + "\n")
print(f"figures in {out}/: " + ", ".join(sorted(p.name for p in out.glob("*.png"))))
