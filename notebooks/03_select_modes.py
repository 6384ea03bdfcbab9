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

# the chain of notebook 2, without the pictures: test modes, FE modes, correlation; the fit at
# order 90 as the bundled study file (notebook 2's default order planning finds the same modes)
test = emacorr.io.read_many([DATA / "housing_test_frf.uff", DATA / "housing_test_geometry.uff"])
model = build_housing(load_config())
fe_modes = solve_band(model, 0.0, 3000.0)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # the order-90 note and the two base-plate modes no sensor sees (notebook 2)
    test_modes = fit(test.frf, band_hz=(400.0, 3000.0), max_order=90).normal_modes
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
# The test of a mode set is the response it predicts. `emacorr.sim.dominance` sweeps the rig
# once with the converged reference casing (every FE mode up to 1.5 x the 2nd mesh harmonic at
# the top speed, about 8.4 kHz, plus the static residual flexibility from the FE stiffness) and
# splits the three accelerometers' mesh-order lines into the contributions of the casing
# modes. A subset's lines then follow by algebra: its modes in full, the modes left out by their
# static part (the residual flexibility keeps it), under the reference's bearing forces. The
# truncation error of a set is the largest |dB| difference from the reference over the speeds
# (lines more than 20 dB below the largest of their sensor and order left out). The sweep runs
# the study's 500-6000 rpm in 500 rpm steps with one recorded revolution after the run-in (the
# response is periodic in a revolution, so its mesh-order lines are exact over one).

# %%
from dataclasses import replace

from emacorr.sim import load_rig
from emacorr.sim.dominance import explain, modal_contributions, set_report, smallest_set

rig = load_rig()
reference = modal_contributions(rig, speeds_rpm=np.arange(500.0, 6001.0, 500.0),
                                options=replace(rig.run, record_revolutions=1))
print(f"reference: {reference.source}, mesh harmonics {reference.orders}")
# the reference modes are the same FE housing's modes solved further up: position r = FE mode r + 1
sets = {name: sel.fe_index for name, sel in candidates.items()}
sets["all 0-3 kHz"] = np.arange(len(fe_modes))
dominant, history = smallest_set(reference, 3.0)  # greedy: the smallest set within 3 dB found
sets["dominant within 3 dB (any reference mode)"] = dominant
reports = [set_report(reference, idx, name) for name, idx in sets.items()]
errors = pd.DataFrame([row for r in reports for row in r.rows()])
table = errors.pivot_table(index=["Set", "Modes", "Order"], columns="Sensor", values="Truncation error (dB)", sort=False)
print("dominant set, FE modes:", ", ".join(str(j + 1) for j in dominant))
table.round(1)

# %%
fig, ax = plt.subplots(figsize=(10, 3.6), layout="constrained")
names = [f"{r.label} ({len(r.fe_modes)})" for r in reports]
for o, order in enumerate(reference.orders):
    ax.barh(np.arange(len(reports)) + 0.2 * (1 - 2 * o), [max(r.error_db[o]) for r in reports], 0.4,
            label=f"mesh harmonic {order}")
ax.set_yticks(range(len(reports)), names)
ax.invert_yaxis()
ax.axvline(3.0, color="k", ls=":", lw=0.8)
ax.set_xlabel("truncation error, worst sensor and speed (dB)")
ax.legend()
ax.grid(True, axis="x", alpha=0.3)
plt.show()

# %% [markdown]
# Why each 0-3 kHz FE mode matters to the response, by its dominance (how much the lines change
# when it alone is left out of the reference), set beside the paper's rule:

# %%
why = explain(reference, paper.fe_index)
pd.DataFrame({"FE mode": np.arange(1, len(fe_modes) + 1), "FE (Hz)": fe_modes.frequency_hz.round(1),
              "paper's rule": np.where(np.isin(np.arange(len(fe_modes)), paper.fe_index), "kept", "out"),
              "dominance": [why[r] for r in range(len(fe_modes))]})

# %% [markdown]
# Read the tables per mesh harmonic. The first (the mesh frequency, 233-2800 Hz over the sweep)
# lies inside the 0-3 kHz band; the second reaches 5.6 kHz at 6000 rpm, above it, where only the
# reference has modes, so a 0-3 kHz set, however chosen, is only as good as its static residual
# there. Correlation tells which modes are right; only the truncation error tells whether the set
# is enough, and it is what to quote with a reduced model.
