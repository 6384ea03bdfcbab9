# ---
# jupyter:
#   jupytext:
#     cell_metadata_filter: -all
#     formats: ipynb,py:percent
#     notebook_metadata_filter: -jupytext.text_representation.jupytext_version
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 3. Choosing the casing modes for the simulator
#
# The gear-rotor-casing simulator (notebook 4) represents the housing by a few of its FE
# modes, coupled to the shafts at the bearing bores. Choy, Ruan, Zakrajsek and Oswald kept the
# 8 "dominant" modes of their 25 FE modes in 0-3 kHz: those the test confirmed within a few
# per cent (their Table 2). This notebook builds that set from the correlation of notebook 2,
# says for every FE mode why it is in or out, looks at which modes carry the bearings'
# flexibility, and measures what leaving modes out costs in the simulated casing response.
#
# The housing test is **synthetic** (see notebook 2 and `measurements/README.md`).

# %%
# %matplotlib inline
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import emacorr
import emacorr.io
from emacorr.correlate import correlate
from emacorr.ema import fit
from emacorr.fe import build_housing, load_config, solve_band

ROOT = next(p for p in (Path.cwd(), *Path.cwd().parents) if (p / "measurements" / "data").is_dir())
DATA = ROOT / "measurements" / "data"

# the chain of notebook 2, without the pictures: test modes, FE modes, correlation
test = emacorr.io.read_many([DATA / "housing_test_frf.uff", DATA / "housing_test_geometry.uff"])
test_modes = fit(test.frf, band_hz=(400.0, 3000.0), max_order=90).normal_modes
model = build_housing(load_config())
fe_modes = solve_band(model, 0.0, 3000.0)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # the two base-plate modes no sensor sees (notebook 2)
    corr = correlate(test_modes, fe_modes, test_geometry=test.geometry, fe_geometry=model.geometry)
print(f"{len(test_modes)} test modes, {len(fe_modes)} FE modes, {len(corr.pairing)} pairs")

# %% [markdown]
# ## The paper's rule
#
# Keep an FE mode when the test confirms it: paired (MAC >= 0.6) and within 5 % in
# frequency. The Reason column is the selection's own account.

# %%
from emacorr.select import choose_modes

paper = choose_modes(fe_modes, corr, freq_tol_pct=5.0, min_mac=0.6)
print(f"{len(paper)} of {len(fe_modes)} FE modes kept")
paper.table()

# %% [markdown]
# ## Why the others are out
#
# Every FE mode left out, with the reason: no test mode paired with it, paired but outside
# the tolerance, or a mode that moves no test DOF at all (the clamped base plate's own
# modes; MAC undefined).

# %%
from emacorr.correlate.core import invisible_modes

p = corr.pairing
unseen = set(invisible_modes(fe_modes, corr.fe_at_test.shapes).tolist())
rows = []
for j in sorted(set(range(len(fe_modes))) - set(paper.fe_index.tolist())):
    if j in unseen:
        why = "moves no test DOF (base plate): MAC undefined"
    elif j in p.fe_index:
        k = int(np.flatnonzero(p.fe_index == j)[0])
        err = 100 * (p.fe_hz[k] - p.test_hz[k]) / p.test_hz[k]
        why = f"paired with test mode {p.test_index[k] + 1} at MAC {p.mac[k]:.2f}, but {err:+.1f} % (> 5 %)"
    else:
        best = int(np.argmax(corr.mac[:, j]))
        why = f"no pair: best MAC {corr.mac[best, j]:.2f} with test mode {best + 1} (< 0.6), or its test mode went elsewhere"
    rows.append({"FE mode": j + 1, "FE (Hz)": round(float(fe_modes.frequency_hz[j]), 1), "why out": why})
pd.DataFrame(rows)

# %% [markdown]
# ## Which modes carry the bearings?
#
# The casing acts on the rotor only through the bearing bores, so a mode that the bores do
# not move hardly matters to the gear dynamics, and one that holds much of the bores'
# static flexibility matters even if the test did not see it. The share of each mode in the
# modal static flexibility (sum of phi^2 / omega^2) at the bore-ring nodes, radial directions
# Y and Z (the shafts run along X):

# %%
from emacorr import Dofs
from emacorr.select import flexibility_fraction

bore_node = {b.name: int(b.node_ids[0]) for b in model.bores}  # one node on each bore ring
bearing_dofs = Dofs.from_labels([f"{n}:+{d}" for n in bore_node.values() for d in "YZ"])
share = flexibility_fraction(fe_modes, bearing_dofs)
labels = [f"{name} {d}" for name in bore_node for d in "YZ"]
fig, ax = plt.subplots(figsize=(11, 3.6), layout="constrained")
im = ax.imshow(share, aspect="auto", cmap="viridis", vmin=0, vmax=max(0.3, share.max()))
ax.set_yticks(range(len(labels)), labels, fontsize=8)
ax.set_xticks(range(len(fe_modes)), [f"{f:.0f}" for f in fe_modes.frequency_hz], rotation=90, fontsize=7)
ax.set_xlabel("FE mode (Hz)")
for j in paper.fe_index:
    ax.axvline(j, color="w", lw=0.6, ls=":")
fig.colorbar(im, ax=ax, label="share of the 0-3 kHz flexibility")
ax.set_title("Static flexibility at the bearing bores, per FE mode (dotted: the paper's set)")
plt.show()
print(f"the paper's set holds {share[:, paper.fe_index].sum(axis=1).min():.0%}-"
      f"{share[:, paper.fe_index].sum(axis=1).max():.0%} of the 0-3 kHz modal flexibility at these DOFs")

# %% [markdown]
# ## Candidate sets
#
# Three sets a test engineer might defend: the paper's rule; the paper's rule plus every mode
# holding at least 10 % of the flexibility at a bearing DOF (test partner or not); and all 22
# FE modes of 0-3 kHz, confirmed by the test or not.

# %%
candidates = {
    "paper: paired within 5 %": paper,
    "5 % + bearing flexibility >= 10 %": choose_modes(fe_modes, corr, freq_tol_pct=5.0, min_mac=0.6,
                                                       bearing_dofs=bearing_dofs, min_flex_fraction=0.10),
}
summary = pd.DataFrame([{"set": name, "modes": len(s), "FE modes": ", ".join(str(j + 1) for j in s.fe_index)}
                        for name, s in candidates.items()] + [{"set": "all 0-3 kHz", "modes": len(fe_modes),
                                                               "FE modes": "1-22"}])
summary

# %% [markdown]
# ## What the truncation costs
#
# The test of a mode set is the response it predicts. `emacorr.sim.orders` runs the rig's
# speed sweep with a given casing mode set (plus the static residual flexibility of the modes
# left out, from the FE stiffness) and returns the mesh-order lines at the three casing
# accelerometers; the reference is the rig's converged casing (all FE modes up to 1.25 x the
# 2nd mesh harmonic at the top speed, about 7 kHz). The truncation error is the largest
# |dB| difference over the speeds. To keep this notebook fast it uses only the two speeds
# where the paper saw resonances, 1500 and 5500 rpm, and one recorded revolution after the
# run-in (the response is periodic in a revolution, so its mesh-order lines are exact over one).

# %%
from dataclasses import replace

from emacorr.sim import load_rig
from emacorr.sim.orders import casing_order_amplitudes, truncation_error_db

rig = load_rig()
speeds = np.array([1500.0, 5500.0])
options = replace(rig.run, record_revolutions=1)
kw = dict(config=rig, speeds_rpm=speeds, orders=(1, 2), options=options)
reference = casing_order_amplitudes(None, **kw)
print(f"reference: {reference.n_casing_modes} casing modes + {reference.n_casing_static} static coordinates")
errors = []
for name, sel in [*candidates.items(), ("all 0-3 kHz", None)]:
    modes = fe_modes if sel is None else sel.modes
    err = truncation_error_db(casing_order_amplitudes(modes, **kw), reference)
    for o, order in enumerate(reference.orders):
        errors.append({"set": name, "modes": len(modes), "mesh harmonic": order,
                       **{s: round(float(e), 1) for s, e in zip(reference.sensor_names, err[o])}})
table = pd.DataFrame(errors).set_index(["set", "modes", "mesh harmonic"])
for order, part in table.groupby(level="mesh harmonic"):
    print(f"mesh harmonic {order}: truncation error {part.to_numpy().min():.1f} to {part.to_numpy().max():.1f} dB "
          "over the sets and sensors")
fig, axes = plt.subplots(1, len(reference.orders), figsize=(12, 3.8), layout="constrained", sharey=True)
for ax, order in zip(axes, reference.orders):
    part = table.xs(order, level="mesh harmonic").droplevel("modes")
    part.plot.barh(ax=ax, legend=order == reference.orders[0])
    ax.set_xlabel("truncation error (dB, largest over 1500 and 5500 rpm)")
    ax.set_title(f"mesh harmonic {order}")
    ax.grid(True, axis="x", alpha=0.3)
plt.show()
table

# %% [markdown]
# Read the table per mesh harmonic. The first (the mesh frequency: 700 Hz at 1500 rpm,
# 2567 Hz at 5500 rpm) lies inside the 0-3 kHz band of every candidate. The second (1400 and
# 5133 Hz) lies above 3 kHz at 5500 rpm, where only the reference has modes: there a
# 0-3 kHz set, however chosen, is only as good as its static residual. Correlation tells which
# modes are right; only this error tells whether the set is enough, and it is what to quote
# with a reduced model.
