"""The numbers README.md and docs/*.md quote from the bundled study are those of
docs/data/study_numbers.json (written by docs/make_study_numbers.py), and the code still gives them.

Oracle: the generated file (issue #17 item 7: "numbers quoted in README/docs come from a generated
file the tests check").  The cheap test fails when a quoted number is edited or the file changes
without the docs; tests/e2e/test_readme.py recomputes the identification, Table 2, selection and
MAC numbers through the README's own Python example; the slow test here reruns the simulation at
the two peak speeds.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NUMBERS = json.loads((ROOT / "docs" / "data" / "study_numbers.json").read_text())["numbers"]

#: (file, sentence with {key} placeholders) -- every quoted number of the bundled study
QUOTES = [
    ("README.md", "{n_test_modes} identified test modes in 400-3000 Hz against {n_fe_modes} FE modes; a Table 2 of "
                  "{n_pairs} pairs (`table2.md`: first row `{table2_first_row}`); a reduced set of {n_selected} of "
                  "the {n_fe_modes} FE modes paired within 5 %,"),
    ("README.md", "response peaks at {peak_acc_top_rpm} rpm (top sensor, {peak_acc_top_m_s2} m/s^2) and "
                  "{peak_acc_end_rpm} rpm (end sensor, {peak_acc_end_m_s2} m/s^2)"),
    ("docs/study.md", "pLSCF orders 2-90): {n_test_modes} modes, FRF reconstruction error {reconstruction_error_pct} %."),
    ("docs/study.md", "12.5 mm mesh, {fe_nodes} nodes, {fe_elements} elements, clamped base) has {n_fe_modes} modes in "
                      "0-3000 Hz"),
    ("docs/study.md", "**Table 2**: {n_pairs} pairs at MAC >= 0.6 (`demo-out/table2.md`), Difference = (FE - test) / "
                      "test from {diff_min_pct} % to {diff_max_pct} %."),
    ("docs/study.md", "(test mode 1, {test1_hz} Hz, is {diff1_pct} % below FE mode 1 at {fe1_hz} Hz)"),
    ("docs/study.md", "mode {worst_test} ({worst_test_hz} Hz) pairs with FE {worst_fe} ({worst_fe_hz} Hz, MAC "
                      "{worst_mac}), the largest difference; FE modes {invisible_fe} do not move the test DOFs"),
    ("docs/study.md", "Unpaired test modes: {unpaired_test}; unpaired FE modes: {unpaired_fe}."),
    ("docs/study.md", "MAC >= 0.6) {n_selected} of the {n_fe_modes} FE modes are kept: {selected_fe_modes}. "
                      "{left_out_paired} are paired but left out for their frequency"),
    ("docs/study.md", "{n_speeds} speeds {speed_range} rpm, 4 recorded revolutions each"),
    ("docs/study.md", "the largest mesh-frequency responses are {peak_acc_top_m_s2} m/s^2 at the top accelerometer at "
                      "{peak_acc_top_rpm} rpm (mesh {peak_acc_top_mesh_hz} Hz"),
    ("docs/study.md", "{peak_acc_end_m_s2} m/s^2 at the end accelerometer at {peak_acc_end_rpm} rpm (mesh "
                      "{peak_acc_end_mesh_hz} Hz"),
    ("docs/study.md", "Dynamic factor {dynamic_factor_range}."),
    ("docs/correlate.md", "test mode 2 against FE mode 2 gives {mac_test2_real} (real shapes) and {mac_test2_complex} "
                          "(complex shapes)"),
]


def _flat(text: str) -> str:
    return " ".join(text.split())


def test_every_quoted_number_is_the_generated_one():
    texts = {}
    for name, sentence in QUOTES:
        if name not in texts:
            texts[name] = _flat((ROOT / name).read_text(encoding="utf-8"))
        want = _flat(sentence.format(**NUMBERS))
        assert want in texts[name], f"{name} should say: {want!r} (docs/data/study_numbers.json)"


def test_every_generated_number_is_quoted():
    used = {k for _, s in QUOTES for k in re.findall(r"{(\w+)}", s)}
    assert used <= set(NUMBERS)
    not_quoted = {"peak_acc_side_m_s2", "peak_acc_side_rpm", "peak_acc_side_mesh_hz"}  # the side sensor's peak
    unused = set(NUMBERS) - used - not_quoted
    assert not unused, f"generated but not quoted (drop or quote): {sorted(unused)}"


def test_a_changed_number_is_caught():
    """The check is not vacuous: the README with one digit changed fails it."""
    name, sentence = QUOTES[0]
    text = _flat((ROOT / name).read_text(encoding="utf-8"))
    numbers = dict(NUMBERS, n_pairs=str(int(NUMBERS["n_pairs"]) + 1))
    assert _flat(sentence.format(**numbers)) not in text


@pytest.mark.slow
def test_simulation_peaks_are_what_the_code_gives(tmp_path, capsys):
    """The reduced set of the study (FE modes selected_fe_modes of the default housing) at the two peak
    speeds, 4 recorded revolutions, as `emacorr simulate --casing-modes`: the quoted peak amplitudes
    to their printed digit (the response is periodic: one speed does not depend on the others)."""
    import numpy as np

    from emacorr.cli import main
    from emacorr.fe import housing_modes
    from emacorr.io import write

    fe, geom = housing_modes(None, f_lo_hz=0.0, f_hi_hz=3000.0)
    keep = [int(j) - 1 for j in NUMBERS["selected_fe_modes"].split(", ")]
    write(tmp_path / "reduced.uff", modes=fe.select(keep), geometry=geom)
    speeds = f"{NUMBERS['peak_acc_top_rpm']},{NUMBERS['peak_acc_end_rpm']}"
    rc = main(["simulate", "--casing-modes", str(tmp_path / "reduced.uff"), "--speeds", speeds, "--revolutions", "4",
               "--json", "--quiet"])
    out = capsys.readouterr().out
    assert rc == 0
    d = json.loads(out)
    top, end = d["mesh_amplitude"]["acc_top"][0], d["mesh_amplitude"]["acc_end"][1]
    assert f"{top:.1f}" == NUMBERS["peak_acc_top_m_s2"] and f"{end:.1f}" == NUMBERS["peak_acc_end_m_s2"]
    assert np.all(np.isfinite(d["dynamic_factor"]))
