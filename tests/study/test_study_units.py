"""The study's building blocks: exact pickle-free round trips, the cache key, atomic entries,
the docs tables generated from the option declarations.

Oracles: bit equality of the arrays before and after a round trip; numpy's own refusal to load
object arrays without pickle; the key's documented ingredients (content, not path).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import emacorr
import emacorr.io
from emacorr.study.cache import Cache, key_of
from emacorr.study.schema import markdown_table
from emacorr.study.stages import REGISTRY, all_stages
from emacorr.study.store import (
    load_arrays,
    pack_frf,
    pack_geometry,
    pack_modes,
    save_arrays,
    unpack_frf,
    unpack_geometry,
    unpack_modes,
)

from ._util import DATA

ROOT = Path(__file__).resolve().parents[2]


def test_round_trip_is_exact_and_without_pickle(tmp_path):
    c = emacorr.io.read_many([DATA / "housing_test_frf.uff", DATA / "housing_test_geometry.uff"])
    m = emacorr.read(DATA / "housing_asbuilt_modes.uff")
    p = save_arrays(tmp_path / "x.npz", {**pack_frf(c.frf), **pack_geometry(c.geometry), **pack_modes(m.modes)})
    with np.load(p, allow_pickle=False) as z:  # loads: no object arrays inside
        assert all(z[k].dtype.kind != "O" for k in z.files)
    a = load_arrays(p)
    f, g, mm = unpack_frf(a), unpack_geometry(a), unpack_modes(a)
    assert np.array_equal(f.data, c.frf.data) and np.array_equal(f.frequency_hz, c.frf.frequency_hz)
    assert f.responses.labels() == c.frf.responses.labels() and f.kind == c.frf.kind
    assert np.array_equal(g.xyz_m, c.geometry.xyz_m) and np.array_equal(g.node_cs, c.geometry.node_cs)
    assert sorted(g.coordinate_systems) == sorted(c.geometry.coordinate_systems)
    for k, cs in c.geometry.coordinate_systems.items():
        assert np.array_equal(g.coordinate_systems[k].rotation, cs.rotation)
    assert [t.nodes for t in g.trace_lines] == [t.nodes for t in c.geometry.trace_lines]
    assert np.array_equal(mm.shapes, m.modes.shapes) and mm.dofs.labels() == m.modes.dofs.labels()
    assert mm.scaling == m.modes.scaling


def test_fe_geometry_with_elements_round_trips(tmp_path):
    from emacorr.fe import build_housing, load_config

    geo = build_housing(load_config(element_size_m=0.04)).geometry
    assert geo.elements
    back = unpack_geometry(load_arrays(save_arrays(tmp_path / "g.npz", pack_geometry(geo))))
    assert [b.type for b in back.elements] == [b.type for b in geo.elements]
    for b, a in zip(back.elements, geo.elements):
        assert np.array_equal(b.connectivity, a.connectivity) and np.array_equal(b.ids, a.ids)


def test_object_arrays_are_refused(tmp_path):
    with pytest.raises(TypeError, match="pickle"):
        save_arrays(tmp_path / "bad.npz", {"x": np.array([{"a": 1}], dtype=object)})
    assert not (tmp_path / "bad.npz").exists()


def test_key_depends_on_content_not_path(tmp_path):
    a, b = tmp_path / "a.uff", tmp_path / "sub" / "b.uff"
    b.parent.mkdir()
    a.write_text("same")
    b.write_text("same")
    assert key_of("fit", {"f": a}, [], {}) == key_of("fit", {"f": b}, [], {})
    b.write_text("other")
    assert key_of("fit", {"f": a}, [], {}) != key_of("fit", {"f": b}, [], {})
    assert key_of("fit", {"x": 1}, [], {"frf": "k1"}) != key_of("fit", {"x": 1}, [], {"frf": "k2"})
    assert key_of("fit", {"x": 1}, [], {}) != key_of("fe", {"x": 1}, [], {})


def test_failed_stage_leaves_no_entry(tmp_path):
    cache = Cache(tmp_path / "cache")
    with cache.locked():
        with pytest.raises(RuntimeError), cache.build("fit", "k" * 64) as tmp:
            (tmp / "half.npz").write_bytes(b"half")
            raise RuntimeError("killed")
        assert cache.lookup("fit", "k" * 64) is None
        assert not list(cache.root.glob(".tmp-*"))
        with cache.build("fit", "k" * 64) as tmp:
            (tmp / "x.json").write_text("{}")
            e = cache.commit(tmp, "fit", "k" * 64, {"ok": True}, 0.1)
        assert cache.lookup("fit", "k" * 64).summary == {"ok": True}
        assert json.loads((e.folder / "manifest.json").read_text())["files"] == ["x.json"]


def test_leftovers_of_a_killed_run_are_removed(tmp_path):
    cache = Cache(tmp_path / "cache")
    (tmp_path / "cache" / ".tmp-simulate-abc").mkdir(parents=True)
    (tmp_path / "cache" / ".tmp-simulate-abc" / "spectra.csv").write_text("half")
    with cache.locked():
        assert not list(cache.root.glob(".tmp-*"))


def test_one_run_at_a_time(tmp_path):
    from emacorr.errors import EmacorrFileError

    cache = Cache(tmp_path / "cache")
    with cache.locked(), pytest.raises(EmacorrFileError, match="another 'emacorr study' run"), cache.locked():
        pass


def test_docs_list_every_key_of_every_section():
    doc = (ROOT / "docs" / "study.md").read_text()
    for st in all_stages():
        assert f"| `{st.name}` |" in doc, st.name
        for sec, opts in st.sections.items():
            assert f"### {sec}\n\n{markdown_table(opts)}" in doc, f"docs/study.md: section [{sec}] table is stale"
    assert (ROOT / "measurements" / "nasa_rig_study.toml").read_text().strip() in doc
    assert list(REGISTRY)[-1] == "report"


def test_fit_advice_names_the_study_keys():
    """A fit warning in a study names the [fit] keys, not emacorr fit's options (outside review: a
    study said 'try --max-order 48'): the real warning of a 30-order fit of the real plate."""
    import warnings

    import emacorr
    from emacorr.ema import fit
    from emacorr.ema.estimate import estimate_frf
    from emacorr.study.stages.fit import _in_study_words

    time = emacorr.read(ROOT / "tests" / "data" / "mssp-image-tutorial" / "view_0.hdf5").time
    frf = estimate_frf(time, inputs=["force"], outputs=["acc"], n_fft=12800, overlap=0.5, estimator="H1")
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        fit(frf, band_hz=(80, 500), max_order=30)
    msgs = [str(x.message) for x in w if "--max-order" in str(x.message)]
    assert msgs, [str(x.message) for x in w]
    for m in msgs:
        t = _in_study_words(m)
        assert "--" not in t and "fit.max_order" in t, t


def test_cache_prune_keeps_the_current_and_the_most_recent(tmp_path):
    """Cache.prune: per stage the current entry and the `keep` most recently used others stay, older
    ones go; other stages and the lock are untouched; keep < 0 is refused."""
    import json
    import os

    from emacorr.study.cache import Cache

    c = Cache(tmp_path / "cache")
    c.root.mkdir()
    keys = {f"k{i}" + "0" * 30: 1000.0 + i for i in range(5)}
    for k, t in keys.items():
        f = c.folder("fit", k)
        f.mkdir()
        (f / "manifest.json").write_text(json.dumps({"stage": "fit", "key": k}))
        os.utime(f, (t, t))
    other = c.folder("fe", "x" * 32)
    other.mkdir()
    (other / "manifest.json").write_text("{}")
    current = "k0" + "0" * 30  # the oldest is the one in use
    removed = c.prune({"fit": current}, keep=2)
    left = sorted(p.name for p in c.root.glob("fit-*"))
    assert left == sorted(c.folder("fit", k).name for k in (current, "k4" + "0" * 30, "k3" + "0" * 30))
    assert sorted(removed) == sorted(c.folder("fit", k).name for k in ("k1" + "0" * 30, "k2" + "0" * 30))
    assert other.is_dir() and not list(c.root.glob(".old-*"))
    with pytest.raises(ValueError):
        c.prune({"fit": current}, keep=-1)
