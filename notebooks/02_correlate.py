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
# # 2. Test against FE: the gearbox housing
#
# The FE model of the housing is only as good as its agreement with a test. This notebook
# correlates a housing test with the nominal FE housing: the mapping of test points onto the
# FE mesh, the MAC matrix, the paper's Table 2, the shapes side by side, and CoMAC to find
# where the model is wrong.
#
# **The housing test is synthetic** (`measurements/README.md`): the NASA test data of Choy,
# Ruan, Zakrajsek and Oswald (AIAA-92-3494) are not public, so a virtual "as-built" housing
# (top plate 3.9 % thinner, side walls 2.1 % thicker, a 0.15 kg filler cap and a 0.02 kg
# reference accelerometer on the top, an 11 mm mesh) was "measured" at 116 nodes x 3
# directions with one impact at node 12, +Z, and 1 % noise. Because it is synthetic we know
# what the correlation should find.

# %%
# %matplotlib inline
import json
import tempfile
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Image, display

import emacorr
import emacorr.io

ROOT = next(p for p in (Path.cwd(), *Path.cwd().parents) if (p / "measurements" / "data").is_dir())
DATA = ROOT / "measurements" / "data"
PICTURES = Path(tempfile.mkdtemp(prefix="emacorr-nb02-"))  # the pyvista images are rendered to files here

test = emacorr.io.read_many([DATA / "housing_test_frf.uff", DATA / "housing_test_geometry.uff"])
frf, test_geometry = test.frf, test.geometry
print(frf)
print(test_geometry)

# %% [markdown]
# ## The test: geometry and FRFs
#
# 116 nodes on the outer walls (40 on the top plate, 20 on each side wall, 18 on each end
# wall around the bearing bores), six of them measured in turned local frames (record 18 of
# the geometry file). The pyvista picture is rendered off-screen.

# %%
from emacorr.report.ema_plots import plot_frfs
from emacorr.report.shapes3d import write_geometry_png

display(Image(filename=write_geometry_png(PICTURES / "test_geometry.png", test_geometry, window_size=(800, 500),
                                          title="test geometry: 116 nodes, 5 trace lines")))
fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
plot_frfs(frf, ax=ax, title="348 accelerances, impact at 12:+Z")
plt.show()

# %% [markdown]
# ## Test modes
#
# Identified as in notebook 1 (pLSCF, stabilization, LSFD) in the paper's 0-3 kHz range
# above the first housing mode, 400-3000 Hz, with the default options: with one reference the
# pLSCF needs high orders, and the fit plans them from the data. The real normal modes (unit
# modal mass from the driving point) go on to the
# correlation. Since the test is synthetic, the identification can be checked against the
# as-built model's own modes (`housing_asbuilt_modes.uff`).

# %%
from emacorr.correlate import mac
from emacorr.ema import fit

result = fit(frf, band_hz=(400.0, 3000.0))
test_modes = result.normal_modes
print(f"model orders {result.stabilization.order.min()}-{result.stabilization.order.max()}: {len(test_modes)} modes, "
      f"FRF reconstruction error {result.reconstruction.overall:.1%}")
truth = emacorr.read(DATA / "housing_asbuilt_modes.uff").modes.band(400.0, 3000.0)
nearest = np.argmin(np.abs(test_modes.frequency_hz[:, None] - truth.frequency_hz[None, :]), axis=1)
pd.DataFrame({
    "test mode": np.arange(1, len(test_modes) + 1),
    "identified (Hz)": test_modes.frequency_hz.round(2),
    "damping (%)": (100 * test_modes.damping_ratio).round(3),
    "as-built truth (Hz)": truth.frequency_hz[nearest].round(2),
    "error (%)": (100 * (test_modes.frequency_hz - truth.frequency_hz[nearest]) / truth.frequency_hz[nearest]).round(3),
    "MAC with truth": mac(test_modes.real_shapes(), truth.shapes)[np.arange(len(nearest)), nearest].round(4),
})

# %% [markdown]
# ## The FE housing
#
# The nominal housing (bundled NASA-rig defaults, `emacorr/data/housing_nasa.toml`): plates
# and beams on a 12.5 mm mesh, clamped base, all modes in 0-3000 Hz by shift-invert Lanczos
# with a Sturm-sequence check.

# %%
from emacorr.fe import build_housing, load_config, solve_band

model = build_housing(load_config())
fe_modes = solve_band(model, 0.0, 3000.0)
print(model)
print(f"{len(fe_modes)} FE modes in 0-3000 Hz:", np.round(fe_modes.frequency_hz, 1))
display(Image(filename=write_geometry_png(PICTURES / "fe_mesh.png", model.geometry, window_size=(800, 500),
                                          title=f"FE mesh: {model.n_nodes} nodes")))

# %% [markdown]
# ## Mapping, MAC and Table 2
#
# Test nodes are not FE nodes (a different mesh), so each test DOF is interpolated on the FE
# surface (shape functions of the element it lies on), with its local sensor frame honoured.
# Two FE modes move only the clamped base plate, where no sensor is: the correlation says so
# and leaves them out. The MAC matrix compares every test shape with every FE shape; the
# optimal pairing (MAC >= 0.6) gives the paper's Table 2.

# %%
from emacorr.correlate import correlate
from emacorr.report.correlation_plots import plot_frequencies, plot_mac

with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    corr = correlate(test_modes, fe_modes, test_geometry=test_geometry, fe_geometry=model.geometry)
for w in caught:
    print("note:", w.message)
dm = corr.dofmap
print(f"{dm.n_matched} of {len(dm.test_dofs)} test DOFs mapped:", dict(zip(*np.unique(dm.method, return_counts=True))),
      f"largest distance to the FE surface {1e3 * dm.distance_m.max():.2f} mm")
pairs = list(zip(corr.pairing.test_index.tolist(), corr.pairing.fe_index.tolist()))
fig, ax = plt.subplots(figsize=(11, 6), layout="constrained")
plot_mac(corr.mac, test_hz=corr.test.frequency_hz, fe_hz=fe_modes.frequency_hz, pairs=pairs, ax=ax)
plt.show()

# %%
table2 = corr.table2()
table2

# %%
fig, ax = plt.subplots(figsize=(6, 5.5), layout="constrained")
plot_frequencies(corr.pairing.test_hz, corr.pairing.fe_hz, band_pct=5.0, mac=corr.pairing.mac, ax=ax)
plt.show()
outside = table2[table2["Difference (%)"].abs() > 5.0]
print(f"{len(table2)} pairs; outside the paper's 5 %: test modes {outside['Test mode'].tolist()}")

# %% [markdown]
# ## Shapes side by side
#
# Test wireframe (left) and FE surface (right) of the best pair and of the pair with the
# lowest MAC; the FE shape is turned to the test's sign by the modal scale factor.

# %%
from emacorr.correlate import modal_scale_factor
from emacorr.report.shapes3d import write_pair_png

p = corr.pairing
for k in (int(np.argmax(p.mac)), int(np.argmin(p.mac))):
    i, j = int(p.test_index[k]), int(p.fe_index[k])
    msf = modal_scale_factor(corr.test.shapes[:, [i]], corr.fe_at_test.shapes[:, [j]])[0]
    png = write_pair_png(PICTURES / f"pair_{k}.png", corr.test, test_geometry, i, fe_modes, model.geometry, j,
                         fe_sign=float(np.sign(np.real(msf))), mac=float(p.mac[k]), window_size=(1000, 430))
    display(Image(filename=png))

# %% [markdown]
# ## CoMAC: where does the model disagree?
#
# The coordinate MAC of each test DOF over all pairs is 1 where test and FE move alike in
# every paired mode and drops where they differ. Averaged per wall and direction, and drawn on
# the test geometry (each node coloured by its lowest CoMAC), it points at the region to fix.

# %%
comac = corr.comac()
d = corr.test.dofs
wall = np.select([d.node <= 40, d.node <= 60, d.node <= 80, d.node <= 98],
                 ["top plate", "side wall y-", "side wall y+", "front end wall"], "rear end wall")
per_dof = pd.DataFrame({"DOF": d.labels(), "wall": wall, "direction": np.array(["X", "Y", "Z"])[d.direction - 1],
                        "CoMAC": comac})
print("lowest CoMAC:", ", ".join(f"{r.DOF} {r.CoMAC:.2f}" for r in per_dof.nsmallest(8, "CoMAC").itertuples()))
per_dof.pivot_table(index="wall", columns="direction", values="CoMAC", aggfunc="mean").round(3)

# %%
import pyvista as pv

node_ids = test_geometry.node_ids
node_comac = np.array([comac[d.node == n].min() if np.any(d.node == n) else np.nan for n in node_ids])
xyz = test_geometry.xyz_m
segments = np.array([s for line in test_geometry.trace_lines for s in line.segments()])
ix = test_geometry.node_index(segments.ravel()).reshape(-1, 2)
info = json.loads((DATA / "housing_test_info.json").read_text())  # the synthetic test's known truth
masses = np.array([m["xyz_m"] for m in info["as_built_masses"]])
pl = pv.Plotter(off_screen=True, window_size=[800, 560])
pl.set_background("white")
pl.add_mesh(pv.PolyData(xyz, lines=np.hstack([np.full((len(ix), 1), 2), ix]).ravel()), color="grey", line_width=1)
pl.add_mesh(pv.PolyData(xyz), scalars=node_comac, cmap="RdYlGn", clim=[0.5, 1.0], point_size=14,
            render_points_as_spheres=True,
            scalar_bar_args={"title": "lowest CoMAC", "color": "black", "vertical": True, "position_x": 0.85})
pl.add_point_labels(masses, [f"{m['name']} {m['mass_kg']:g} kg" for m in info["as_built_masses"]], font_size=11,
                    point_color="black", point_size=10, shape_opacity=0.6, always_visible=True)
pl.view_isometric()
pl.screenshot(PICTURES / "comac.png")
pl.close()
display(Image(filename=PICTURES / "comac.png"))

# %% [markdown]
# Known answer: the as-built housing differs from the model in its top plate (3.9 % thinner)
# and the two masses on it (labelled), and only by 2 % in the side walls. The lowest CoMAC
# values lie on the top plate, in Z, next to the two masses (and on the rear end wall); the
# side walls correlate well.
#
# ## Updating the FE model
#
# CoMAC points at the top plate and its fittings, so those become the updating parameters:
# the top and side plate thicknesses and a lumped mass at the filler cap's position (start
# 0 kg). `emacorr.update` re-pairs the modes by MAC at every step and fits the paired
# frequencies and MACs by regularised Gauss-Newton with the analytic sensitivities. To keep
# this notebook under a minute it runs on a coarse 20 mm FE mesh; the coarse mesh's own
# stiffness error then goes into the parameters too (`emacorr update` on the default
# 12.5 mm mesh is the real run; the tests of `tests/update/` show it).

# %%
from emacorr.fe import LumpedMass
from emacorr.update import make_parameter, update

coarse = load_config(element_size_m=0.02).with_(masses=(LumpedMass("oil_filler_cap", (0.06, -0.08, 0.22), 0.0),))
params = [make_parameter(coarse, "thickness.top_m"), make_parameter(coarse, "thickness.side_m"),
          make_parameter(coarse, "masses.oil_filler_cap.mass_kg", 0.0, 0.5)]
updated = update(coarse, params, test_modes, test_geometry=test_geometry)
print(f"{updated.iterations} iterations, {updated.fe_solves} FE solves, converged: {updated.converged} "
      f"({updated.stop_reason}), {updated.elapsed_s:.0f} s")
as_built = [info["as_built_changes"]["t_top_m"], info["as_built_changes"]["t_side_m"],
            sum(m["mass_kg"] for m in info["as_built_masses"])]
pd.DataFrame({"parameter": [q.key for q in updated.parameters], "start": updated.start, "updated": updated.values,
              "std": updated.std, "as-built (truth)": as_built})

# %%
before, after = updated.before, updated.after
fig, ax = plt.subplots(figsize=(9, 3.8), layout="constrained")
x = np.arange(len(before))
ax.bar(x - 0.2, 100 * before.freq_error, 0.4, label=f"nominal model (largest {100 * np.abs(before.freq_error).max():.1f} %)")
ax.bar(x + 0.2, 100 * after.freq_error, 0.4, label=f"updated (largest {100 * np.abs(after.freq_error).max():.1f} %)")
ax.set_xticks(x, [f"{test_modes.frequency_hz[i]:.0f}" for i in before.test_index], rotation=45)
ax.set_xlabel("test mode (Hz)")
ax.set_ylabel("FE - test (%)")
ax.axhspan(-1, 1, color="0.9", zorder=0)
ax.legend()
ax.grid(True, axis="y", alpha=0.3)
ax.set_title("paired frequencies before and after updating (coarse mesh)")
plt.show()
print(f"mean MAC of the pairs: {before.mac.mean():.3f} before, {after.mac.mean():.3f} after")
