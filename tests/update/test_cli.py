"""`emacorr update` end to end through files: a coarse housing TOML, a "test" UFF (the same housing
with the top plate 8 % thinner and the side walls 6 % thicker, at the 116 virtual-test nodes), the
updated TOML read back (issue #12)."""

from __future__ import annotations

import json

import pytest

from emacorr.cli import main
from emacorr.fe import build_housing, default_config_path, load_config, solve_band
from emacorr.io import write

from ._virtual import virtual_test_module

H = 0.03
TRUE = {"t_top_m": 0.00635 * 0.92, "t_side_m": 0.0095 * 1.06}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("update")
    text = default_config_path().read_text()
    assert text.count("element_size_m = 0.0125") == 1
    (d / "coarse.toml").write_text(text.replace("element_size_m = 0.0125", f"element_size_m = {H}"))
    cfg = load_config(d / "coarse.toml")
    true_cfg = cfg.with_(**TRUE)
    model = build_housing(true_cfg)
    mvt = virtual_test_module()
    ids, _, geom = mvt.pick_test_nodes(model, true_cfg)
    test = mvt.modes_at_test(solve_band(model, 0.0, 2200.0), ids, geom)
    write(d / "test.uff", modes=test, geometry=geom)
    return d


def test_cli_json_and_updated_toml(files, tmp_path, capsys):
    out = tmp_path / "updated.toml"
    rc = main(["update", "--test", str(files / "test.uff"), "--fe", "housing", "--config", str(files / "coarse.toml"),
               "--parameter", "thickness.top_m:0.004:0.008", "--parameter", "thickness.side_m", "--out", str(out),
               "--json", "--quiet"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    obj = json.loads(cap.out)  # ONE object
    for k in ("parameters", "pairs_before", "pairs_after", "iterations", "fe_solves", "converged", "elapsed_s"):
        assert k in obj
    assert obj["converged"] and obj["fe_solves"] >= obj["iterations"] + 1
    assert [p["key"] for p in obj["parameters"]] == ["thickness.top_m", "thickness.side_m"]
    assert set(obj["parameters"][0]) == {"key", "before", "after", "std"}
    assert obj["parameters"][0]["before"] == 0.00635
    assert set(obj["pairs_after"][0]) == {"test_mode", "fe_mode", "test_hz", "fe_hz", "diff_pct", "mac"}
    assert max(abs(p["diff_pct"]) for p in obj["pairs_before"]) > 3.0
    assert max(abs(p["diff_pct"]) for p in obj["pairs_after"]) <= 0.1
    # the written TOML gives the true housing back (and keeps everything else of the source file)
    cfg = load_config(out)
    assert abs(cfg.t_top_m / TRUE["t_top_m"] - 1) < 5e-3 and abs(cfg.t_side_m / TRUE["t_side_m"] - 1) < 5e-3
    assert cfg.element_size_m == H and cfg.sensors == load_config(files / "coarse.toml").sensors
    text = out.read_text()
    assert "# updated: 0.00635 ->" in text and "[est]" in text  # comments of the source kept
    names = sorted(p.name for p in tmp_path.iterdir())
    for n in ("updated_table2.csv", "updated_table2.md", "updated_table2.html", "updated_parameters.csv",
              "updated_frequencies.png"):
        assert n in names
    assert obj["written"][0] == str(out)


@pytest.mark.parametrize(("argv", "pattern"), [
    (["--parameter", "thickness.roof_m"], "--parameter 'thickness.roof_m'.*unknown key path"),
    (["--parameter", "thickness.top_m:0.007:0.009"], "bounds 0.007:0.009 exclude the start value 0.00635"),
    (["--parameter", "thickness.top_m", "--out", "x.inp"], "--out x.inp: expected a file name ending in .toml"),
    (["--parameter", "thickness.top_m", "--prior-std-pct", "0"], "--prior-std-pct: expected a finite value > 0"),
])
def test_cli_bad_input_names_the_option(files, capsys, argv, pattern):
    import re

    rc = main(["update", "--test", str(files / "test.uff"), "--fe", "housing", "--config",
               str(files / "coarse.toml"), *argv])
    err = capsys.readouterr().err
    assert rc == 2
    assert re.search(pattern, err), err


def test_cli_refuses_a_mode_file_as_fe(files, capsys):
    rc = main(["update", "--test", str(files / "test.uff"), "--fe", str(files / "test.uff"), "--parameter",
               "thickness.top_m"])
    assert rc == 2 and "update works on the built-in housing model" in capsys.readouterr().err


def test_updated_toml_adds_a_key_the_source_does_not_spell(tmp_path):
    from emacorr.update import make_parameter
    from emacorr.update.configfile import updated_toml

    src = '[thickness]\ntop_m = 0.006\n\n[[masses]]\nname = "cap"\nxyz_m = [0.0, 0.0, 0.22]\nmass_kg = 0.0\n'
    (tmp_path / "a.toml").write_text(src)
    cfg = load_config(tmp_path / "a.toml")
    ps = [make_parameter(cfg, "thickness.side_m"), make_parameter(cfg, "masses.cap.mass_kg", 0.0, 1.0),
          make_parameter(cfg, "material.density_kg_m3")]
    text = updated_toml(src, cfg, ps, [0.01, 0.2, 7800.0])
    (tmp_path / "b.toml").write_text(text)
    new = load_config(tmp_path / "b.toml")
    assert (new.t_top_m, new.t_side_m, new.masses[0].mass_kg, new.density_kg_m3) == (0.006, 0.01, 0.2, 7800.0)


def test_cli_out_in_a_new_folder_is_made_after_the_update(files, tmp_path, capsys):
    out = tmp_path / "new" / "deeper" / "updated.toml"
    rc = main(["update", "--test", str(files / "test.uff"), "--fe", "housing", "--config", str(files / "coarse.toml"),
               "--parameter", "thickness.top_m", "--out", str(out), "--quiet"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert out.is_file() and (out.parent / "updated_table2.csv").is_file()
    # a wrong extension in a new folder is refused before any work, and no folder is made
    bad = tmp_path / "other" / "updated.txt"
    assert main(["update", "--test", str(files / "test.uff"), "--fe", "housing", "--config", str(files / "coarse.toml"),
                 "--parameter", "thickness.top_m", "--out", str(bad)]) == 2
    assert "expected a file name ending in .toml" in capsys.readouterr().err
    assert not (tmp_path / "other").exists()
