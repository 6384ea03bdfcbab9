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
# # 1. From a real test to modes: the plate
#
# A test engineer's first job: turn measured signals into modes they can trust. The data are
# **real**: a swept-sine test (60-500 Hz) of a thin plate, force and acceleration sampled at
# 25.6 kHz for 2 s, from [ladisk/mssp-image-tutorial](https://github.com/ladisk/mssp-image-tutorial)
# (MIT, `measurements/LICENSES.md`). The same steps run from the command line as
# `emacorr study measurements/plate_study.toml --until fit`; here they are the library calls.
#
# Steps: time data -> H1 FRF and coherence -> CMIF -> pLSCF stabilization -> mode table ->
# synthesised FRF over the measured one -> the same fit in other bands.

# %%
# %matplotlib inline
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import emacorr
from emacorr.ema import cmif, estimate_frf, fit

# the repository root: this notebook runs from notebooks/ (or from the root)
ROOT = next(p for p in (Path.cwd(), *Path.cwd().parents) if (p / "measurements" / "data").is_dir())
DATA = ROOT / "measurements" / "data"

time_data = emacorr.read(DATA / "view_0.hdf5").time
print(time_data)
print("channels:", dict(zip(time_data.channels, time_data.units)))

# %% [markdown]
# ## The signals
#
# The force sweeps up in frequency over the 2 s; the acceleration grows wherever the sweep
# passes a resonance.

# %%
t = np.arange(time_data.data.shape[1]) / time_data.sample_rate_hz
fig, axes = plt.subplots(2, 1, figsize=(9, 4.5), sharex=True, layout="constrained")
for ax, name in zip(axes, ("force", "acc")):
    k = time_data.channel_index(name)
    ax.plot(t, time_data.data[k], lw=0.3)
    ax.set_ylabel(f"{name} ({time_data.units[k]})")
    ax.grid(True, alpha=0.3)
axes[-1].set_xlabel("time (s)")
plt.show()

# %% [markdown]
# ## FRF and coherence
#
# H1 estimate, Hann window, 2 Hz lines (eight-odd averages with 50 % overlap), as in
# `plate_study.toml`. The coherence says where the FRF can be believed: the sweep covers
# 60-500 Hz, so outside that range there is no excitation and the coherence collapses.

# %%
from emacorr import Dofs
from emacorr.report.ema_plots import plot_coherence, plot_frfs

frf = estimate_frf(time_data, inputs=["force"], outputs=["acc"], estimator="H1", df_hz=2.0, f_max_hz=1000.0,
                   response_dofs=Dofs.from_labels(["2:+Z"]), reference_dofs=Dofs.from_labels(["1:+Z"]))
print(frf)
swept = (frf.frequency_hz >= 80) & (frf.frequency_hz <= 500)
print(f"coherence in 80-500 Hz: median {np.median(frf.coherence[0, 0, swept]):.3f}, "
      f"minimum {frf.coherence[0, 0, swept].min():.3f}")
fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
plot_frfs(frf, ax=a1, title="H1 accelerance, plate")
plot_coherence(frf, ax=a2)
plt.show()

# %% [markdown]
# ## CMIF
#
# The complex mode indicator function (singular values of the FRF matrix per line) shows the
# modes as peaks. With one reference and one response it is simply |H|; with many references
# (the housing in notebook 2) its lower curves separate close modes.

# %%
from emacorr.report.ema_plots import plot_cmif

band60 = frf.band(60.0, 600.0)
fig, ax = plt.subplots(figsize=(9, 3.5), layout="constrained")
plot_cmif(band60.frequency_hz, cmif(band60), ax=ax)
plt.show()

# %% [markdown]
# ## Stabilization
#
# Poly-reference least-squares complex frequency (pLSCF) poles for model orders 2-40 in the
# band 80-500 Hz, as `plate_study.toml` sets them (without `max_order=` the fit plans the
# orders from the data; the last section compares the two). A pole is stable when its
# frequency, damping and participation vector repeat from one order to the next; the automatic
# selection turns the stable columns into modes (red lines).

# %%
from emacorr.report.ema_plots import plot_stabilization

BAND_HZ = (80.0, 500.0)
result = fit(frf, band_hz=BAND_HZ, max_order=40)
print(f"model orders {result.stabilization.order.min()}-{result.stabilization.order.max()}, "
      f"{len(result.modes)} modes")
fig, ax = plt.subplots(figsize=(10, 5), layout="constrained")
plot_stabilization(result.stabilization, frequency_hz=result.band_frf.frequency_hz, curve=result.cmif[0],
                   selected_hz=result.modes.frequency_hz, ax=ax,
                   title=f"Stabilization, {BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz")
plt.show()

# %% [markdown]
# ## Mode table
#
# Natural frequency, damping ratio and the quality indicators (MPC, MCF are trivial with one
# response). The data's publishers read peaks near 128, 212, 269, 350 and 456 Hz off an H1
# plot (`tests/data/PROVENANCE.md`); a peak of a mode with 1-4 % damping sits within a few
# per cent of its natural frequency.

# %%
modes = result.modes
published_hz = np.array([128.0, 212.0, 269.0, 350.0, 456.0])
near = published_hz[np.argmin(np.abs(modes.frequency_hz[:, None] - published_hz[None, :]), axis=1)]
table = pd.DataFrame({
    "mode": np.arange(1, len(modes) + 1),
    "frequency (Hz)": modes.frequency_hz.round(2),
    "damping (%)": (100 * modes.damping_ratio).round(2),
    "MPC": result.mpc.round(3),
    "published peak (Hz)": near,
    "difference (%)": (100 * (modes.frequency_hz - near) / near).round(1),
})
print(f"FRF reconstruction error over the band: {result.reconstruction.overall:.1%}")
table

# %% [markdown]
# ## Synthesis overlay
#
# The identified modes (plus upper and lower residuals) re-synthesise the FRF: dashed over the
# measured curve. Where they part, a mode is missing or the data are poor.

# %%
from emacorr.report.ema_plots import plot_frf_overlay

fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
plot_frf_overlay(result.band_frf, result.synthesised, ax=ax)
plt.show()

# %% [markdown]
# ## Change the band: do the modes move?
#
# An engineer picks the band by eye, so the answer must not depend on it: the same physical
# modes, within 0.1 % in frequency (emacorr issue #10), for any band that holds them away
# from its edges. The same call in four bands, once with the study file's orders (2-40) and
# once with the orders the fit plans from the data (the default); each mode of the 80-500 Hz,
# order-40 fit is looked up in the others (nearest mode within 3 %; NaN = not found).

# %%
bands = [(80.0, 500.0), (60.0, 600.0), (100.0, 480.0), (50.0, 1000.0)]
ref = result.modes.frequency_hz
found = pd.DataFrame(index=pd.Index(ref.round(2), name="mode of the 80-500 Hz fit (Hz)"))
for max_order, label in ((40, "orders 2-40"), (None, "default orders")):
    for lo, hi in bands:
        r = fit(frf, band_hz=(lo, hi), max_order=max_order)
        f = r.modes.frequency_hz
        j = np.argmin(np.abs(f[:, None] - ref[None, :]), axis=0)
        found[f"{lo:g}-{hi:g} Hz, {label}"] = np.where(np.abs(f[j] - ref) / ref < 0.03, f[j], np.nan)
        print(f"{label:>14}, {lo:4g}-{hi:<4g} Hz: orders up to {r.stabilization.order.max()}, {len(f)} modes "
              f"({', '.join(f'{x:.1f}' for x in f)} Hz), reconstruction error {r.reconstruction.overall:.1%}")
shift_pct = 100 * (found.to_numpy() - ref[:, None]) / ref[:, None]
pd.DataFrame(shift_pct, index=found.index, columns=found.columns).round(3).T  # one row per band and order setting

# %% [markdown]
# The table is the shift of each mode (columns) from its reference value, in per cent (NaN: not found).
# Read it with the printout as it stands: a shift above 0.1 % or a NaN means the fit depends
# on the band, and a mode count above five means poles that are not the plate's five modes
# (the printout lists them; they are not in the table). Beyond the sweep's 60-500 Hz range the
# FRF is noise (coherence above), so the widest band also asks the fit to ignore lines without
# excitation.

# %%
for label in ("orders 2-40", "default orders"):
    cols = [k for k, c in enumerate(found.columns) if c.endswith(label)]
    print(f"{label}: largest shift {np.nanmax(np.abs(shift_pct[:, cols])):.3f} %, "
          f"modes not found: {int(np.isnan(shift_pct[:, cols]).sum())} of {shift_pct[:, cols].size}")
