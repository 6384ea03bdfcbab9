"""``emacorr inspect`` on what emacorr itself writes: data files read, the others described plainly.

Oracle: issue #17 item 4 ("inspect reads what emacorr writes, or says plainly which of its
outputs are not data files"); the counts are the FE model's own (``fe housing --json``: nodes,
modes) and the deck's own header line ("N nodes, M elements").
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from emacorr.cli import main


@pytest.fixture(scope="module")
def fe_outputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("fe")
    rc = main(["fe", "housing", "--band", "0", "800", "--quiet", "--out", str(d / "fe.uff"),
               "--export-inp", str(d / "fe.inp"), "--export-vtu", str(d / "fe.vtu")])
    assert rc == 0
    return d


def _inspect(capsys, *paths, json_out=False):
    rc = main(["inspect", *(["--json"] if json_out else []), *map(str, paths)])
    out, err = capsys.readouterr()
    return rc, out, err


def test_vtu_and_inp_are_described_with_their_counts(capsys, fe_outputs):
    rc, out, err = _inspect(capsys, fe_outputs / "fe.uff", json_out=True)
    assert rc == 0, err
    uff = json.loads(out)
    n_nodes, n_modes = uff["geometry"]["n_nodes"], uff["modes"]["count"]
    rc, out, err = _inspect(capsys, fe_outputs / "fe.vtu", fe_outputs / "fe.inp", json_out=True)
    assert rc == 0, err
    s = json.loads(out)
    assert s["frf"] is None and s["modes"] is None
    vtu, inp = s["outputs"]
    assert vtu["kind"] == "vtk" and vtu["data_file"] is False
    assert vtu["n_points"] == n_nodes and vtu["n_modes"] == n_modes
    assert vtu["frequency_hz"] == pytest.approx(uff["modes"]["frequency_hz"], abs=0.05)  # names keep 0.1 Hz
    head = (fe_outputs / "fe.inp").read_text().splitlines()[1]  # '** model housing: N nodes, M elements, ...'
    assert f"{inp['n_nodes']} nodes, {inp['n_elements']} elements" in head
    assert inp["n_nodes"] == n_nodes and inp["n_modes"] == n_modes


def test_text_output_says_which_are_not_data_files(capsys, fe_outputs, tmp_path):
    (tmp_path / "mac.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 16)
    rc, out, err = _inspect(capsys, fe_outputs / "fe.uff", fe_outputs / "fe.vtu", fe_outputs / "fe.inp",
                            tmp_path / "mac.png")
    assert rc == 0, err
    assert out.splitlines()[0] == f"files: {fe_outputs / 'fe.uff'}"
    tail = out[out.index("not data files (emacorr outputs):"):].splitlines()
    assert tail[1].startswith(f"  {fe_outputs / 'fe.vtu'}: VTK unstructured grid")
    assert "not a data file emacorr reads (the modes and nodes are in the --out UFF)" in tail[1]
    assert "CalculiX/Abaqus input deck" in tail[2] and "run 'ccx' and inspect its .frd results" in tail[2]
    assert tail[3] == f"  {tmp_path / 'mac.png'}: PNG picture; a picture or report, not a data file"


def test_table2_csv_is_a_result_table(capsys, tmp_path):
    from emacorr.correlate.table2 import table2_from_frequencies

    table2_from_frequencies([100.0, 200.0], [101.0, 199.0], mac=[0.9, 0.8]).to_csv(tmp_path / "table2.csv", index=False)
    rc, out, err = _inspect(capsys, tmp_path / "table2.csv")
    assert rc == 0, err
    assert "Table 2, test against FE natural frequencies and MAC (emacorr correlate --out): 2 rows" in out


class _Sweep:
    """The few SweepResult members the simulate writers use: 2 speeds, 1 sensor, one line each."""

    speeds_rpm = np.array([1500.0, 3000.0])
    sensor_names = ("acc_top",)
    mesh_orders = np.array([28.0])

    def spectra(self):
        out = []
        for r in self.speeds_rpm:
            f = np.arange(0, 2000, r / 60 / 2)
            a = np.full((1, f.size), 1e-9)
            a[0, int(round(28 * r / 60 / (r / 60 / 2)))] = 2.0
            out.append((f, a))
        return out

    def mesh_amplitude(self, harmonic=1, mesh=0):
        return np.full((2, 1), 2.0 / harmonic)


def test_simulate_tables_and_spectra_are_described(capsys, tmp_path):
    from emacorr.cli._sim_outputs import _write_mesh_orders, load_spectra, save_spectra

    res = _Sweep()
    _write_mesh_orders(tmp_path / "mesh_orders.csv", res)
    save_spectra(tmp_path / "spectra.npz", res)
    back = load_spectra(tmp_path / "spectra.npz")
    f, a = back["spectra"][0]
    assert a.max() == pytest.approx(2.0, rel=4e-3) and f[56] == pytest.approx(700.0)  # 28 x 1500/60 Hz
    rc, out, err = _inspect(capsys, tmp_path / "mesh_orders.csv", tmp_path / "spectra.npz")
    assert rc == 0, err
    lines = out.splitlines()
    assert "simulated casing acceleration at the mesh orders" in lines[1] and ": 6 rows" in lines[1]
    assert "compressed simulated spectra (emacorr simulate --out): 2 speeds x 1 sensors x" in lines[2]
    assert "dB re 1 µm/s^2" in lines[2]
