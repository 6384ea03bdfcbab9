"""`emacorr correlate` end to end through UFF files."""

import json

import numpy as np
import pytest

from emacorr import Geometry
from emacorr.cli import main
from emacorr.io import write

from .synth import plate, plate_modes, subsample_test


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("corr")
    rng = np.random.default_rng(11)
    geom = plate(12, 8)
    fe = plate_modes(geom, 8)
    test, tgeom, src = subsample_test(rng, fe, geom, n_nodes=30, between=0.2, mode_subset=[0, 1, 2, 3, 5, 6])
    write(d / "fe.uff", modes=fe, geometry=geom)
    write(d / "test.uff", modes=test)
    write(d / "test_geom.uff", geometry=tgeom)
    big = Geometry(tgeom.node_ids, tgeom.xyz_m * 1000.0, tgeom.node_cs, tgeom.coordinate_systems)
    write(d / "test_geom_mm.uff", geometry=big)
    return d, src


def test_cli_json_one_object(files, capsys):
    """Synthetic truth through files (UFF 55 + 15/18, local sensor frames, renumbered nodes):
    --json prints one object whose pairs are the source modes, 1-based, with Table 2 fields."""
    d, src = files
    rc = main(["correlate", "--test", str(d / "test.uff"), "--test-geometry", str(d / "test_geom.uff"),
               "--fe", str(d / "fe.uff"), "--json"])
    out = capsys.readouterr().out
    assert rc == 0
    obj = json.loads(out)  # exactly one JSON document
    assert set(obj) == {"pairs", "mac_of", "unpaired_test", "unpaired_fe", "pairing_score", "ambiguous",
                        "written"} and obj["written"] == []
    assert obj["mac_of"] == "real shapes"
    assert {(p["test_mode"], p["fe_mode"]) for p in obj["pairs"]} == {(i + 1, int(s) + 1) for i, s in enumerate(src)}
    assert obj["unpaired_fe"] == [5, 8]
    p0 = obj["pairs"][0]
    assert set(p0) == {"test_mode", "fe_mode", "test_hz", "fe_hz", "diff_pct", "mac"}
    assert p0["diff_pct"] == round((p0["fe_hz"] - p0["test_hz"]) / p0["test_hz"] * 100, 1)
    assert min(p["mac"] for p in obj["pairs"]) >= 0.9


def test_cli_out_dir_writes_everything(files, tmp_path, capsys):
    """--out writes table2.csv/.md/.tex/.html, mac.png, frequencies.png and one picture per pair."""
    d, _src = files
    out = tmp_path / "out"
    rc = main(["correlate", "--test", str(d / "test.uff"), "--test-geometry", str(d / "test_geom.uff"),
               "--fe", str(d / "fe.uff"), "--out", str(out), "--max-pictures", "2", "--gif"])
    assert rc == 0
    names = sorted(p.name for p in out.iterdir())
    for n in ("table2.csv", "table2.md", "table2.tex", "table2.html", "mac.png", "frequencies.png"):
        assert n in names
    assert len([n for n in names if n.startswith("pair_") and n.endswith(".png")]) == 2
    assert len([n for n in names if n.startswith("pair_") and n.endswith(".gif")]) == 2
    assert not [n for n in names if n.startswith(".")]  # no temporary files left
    assert "| Test mode |" in capsys.readouterr().out  # the Markdown table on stdout without --json


def test_cli_errors(files, capsys):
    """Bad input: mm geometry read as m -> exit 2 with 'mismatched units'; no common DOFs when
    renumbered test nodes meet FE nodes without geometry; a file without modes."""
    d, _ = files
    rc = main(["correlate", "--test", str(d / "test.uff"), "--test-geometry", str(d / "test_geom_mm.uff"),
               "--fe", str(d / "fe.uff")])
    err = capsys.readouterr().err
    assert rc == 2 and "mismatched units" in err and "mm read as m" in err
    rc = main(["correlate", "--test", str(d / "test.uff"), "--fe", str(d / "fe.uff"), "--json"])
    cap = capsys.readouterr()
    assert rc == 2 and "no common DOFs" in cap.err and cap.out == ""
    rc = main(["correlate", "--test", str(d / "test_geom.uff"), "--fe", str(d / "fe.uff")])
    assert rc == 2 and "mode shapes" in capsys.readouterr().err
    rc = main(["correlate", "--test", str(d / "test.uff"), "--fe", str(d / "fe.uff"), "--min-mac", "2"])
    assert rc == 2 and "--min-mac" in capsys.readouterr().err


def test_cli_nan_in_mode_file_names_the_file(files, tmp_path, capsys):
    """A UFF 55 value replaced by NaN: exit 2 with an error naming the file and the NaN."""
    d, _ = files
    text = (d / "test.uff").read_text()
    head, sep, rest = text.partition("\n    55\n")
    lines = rest.split("\n")
    k = next(i for i in range(10, len(lines)) if len(lines[i].split()) >= 3)
    val = lines[k].split()[1]
    lines[k] = lines[k].replace(val, "NaN".rjust(len(val)), 1)
    bad = tmp_path / "bad.uff"
    bad.write_text(head + sep + "\n".join(lines))
    rc = main(["correlate", "--test", str(bad), "--fe", str(d / "fe.uff"), "--json"])
    cap = capsys.readouterr()
    assert rc == 2 and "bad.uff" in cap.err and "NaN" in cap.err and cap.out == ""


def test_cli_align_nodes(files, tmp_path, capsys):
    """Synthetic truth: the test geometry expressed in a rotated, shifted frame (points and sensor
    frames) pairs like the original once --align-nodes gives 4 test:FE node pairs; bad pair text
    is a clear error."""
    from emacorr import CoordinateSystem, read

    from .synth import random_rotations

    d, src = files
    tg = read(d / "test_geom.uff").geometry
    fg = read(d / "fe.uff").geometry
    R = random_rotations(np.random.default_rng(4), 1)[0]
    t = np.array([0.4, -0.2, 1.0])
    moved = Geometry(tg.node_ids, (tg.xyz_m - t) @ R, tg.node_cs,
                     {k: CoordinateSystem(k, rotation=R.T @ cs.rotation) for k, cs in tg.coordinate_systems.items()})
    write(tmp_path / "moved.uff", geometry=moved)
    # the test nodes that sit on FE nodes (subsample_test puts them first) and their FE partners
    from scipy.spatial import cKDTree

    dist, j = cKDTree(fg.xyz_m).query(tg.xyz_m)
    on = np.flatnonzero(dist < 1e-9)[:4]
    pairs = ",".join(f"{tg.node_ids[i]}:{fg.node_ids[j[i]]}" for i in on)
    args = ["correlate", "--test", str(d / "test.uff"), "--test-geometry", str(tmp_path / "moved.uff"),
            "--fe", str(d / "fe.uff"), "--json", "--no-scale-check"]
    assert main(args + ["--align-nodes", pairs]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert {(p["test_mode"], p["fe_mode"]) for p in obj["pairs"]} == {(i + 1, int(s) + 1) for i, s in enumerate(src)}
    assert main(args) == 2  # without the alignment the moved points are nowhere near the FE surface
    assert "no common DOFs" in capsys.readouterr().err
    assert main(args + ["--align-nodes", "1-2,3:4"]) == 2
    assert "--align-nodes" in capsys.readouterr().err


def test_cli_help_shows_a_single_percent_sign(capsys):
    """argparse does not %-format a description (only help strings): the Table 2 column must read
    'difference %', not 'difference %%'."""
    try:
        rc = main(["correlate", "--help"])
    except SystemExit as exc:  # argparse's own exit, if main lets it through
        rc = exc.code
    out = capsys.readouterr().out
    assert rc == 0
    assert "difference %," in " ".join(out.split()) and "%%" not in out


@pytest.mark.parametrize("opt,value", [("--tol-m", "-1"), ("--tol-m", "nan"), ("--freq-window-pct", "-3"),
                                       ("--freq-window-pct", "nan"), ("--fe-max-hz", "0"), ("--fe-max-hz", "inf")])
def test_cli_bad_option_values_name_the_option(files, capsys, opt, value):
    """Wrong option values: exit 2, one 'emacorr: error:' line naming the option, nothing on stdout."""
    d, _ = files
    rc = main(["correlate", "--test", str(d / "test.uff"), "--test-geometry", str(d / "test_geom.uff"),
               "--fe", str(d / "fe.uff"), opt, value, "--json"])
    cap = capsys.readouterr()
    assert rc == 2 and cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"emacorr: error: {opt}: expected")
