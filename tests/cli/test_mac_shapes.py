"""MAC of complex and of real test shapes: one default (real) for the API and the command line alike,
the other on request, and Table 2's MAC header says which.

Oracle: the MAC definition |a^H b|^2 / (a^H a)(b^H b) evaluated by hand with numpy on a synthetic
complex shape whose DOF phases scatter (not mono-phase), and the real approximation's definition
(each column rotated so that sum(phi^2) is real and positive, real part kept; ModeSet.real_shapes).
Issue #17 item 5.
"""

from __future__ import annotations

import numpy as np
import pytest

from emacorr import Dofs, ModeSet
from emacorr.cli import main
from emacorr.correlate import correlate
from emacorr.io import write


def _sets():
    rng = np.random.default_rng(17)
    dofs = Dofs.from_labels([f"{n}:+Z" for n in range(1, 13)])
    fe_phi = np.linalg.qr(rng.standard_normal((12, 3)))[0]
    phase = np.exp(1j * (0.3 + 0.5 * rng.standard_normal((12, 3))))  # scattered phases: not mono-phase
    test_phi = fe_phi * phase
    fe = ModeSet(np.array([100.0, 200.0, 300.0]), np.zeros(3), fe_phi, dofs, source="fe")
    test = ModeSet(np.array([101.0, 198.0, 305.0]), np.full(3, 0.01), test_phi, dofs, source="test")
    return test, fe


def _mac(a, b):
    return abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)


def test_default_is_the_mac_of_real_shapes_and_complex_on_request():
    test, fe = _sets()
    phi = np.asarray(test.shapes)
    ang = 0.5 * np.angle(np.sum(phi * phi, axis=0))
    real = np.real(phi * np.exp(-1j * ang))
    c_real = correlate(test, fe)
    c_cplx = correlate(test, fe, shapes="complex")
    for k in range(3):
        assert c_real.mac[k, k] == pytest.approx(_mac(real[:, k], fe.shapes[:, k]), rel=1e-12)
        assert c_cplx.mac[k, k] == pytest.approx(_mac(phi[:, k], fe.shapes[:, k]), rel=1e-12)
    assert np.all(np.diag(c_cplx.mac) < np.diag(c_real.mac))  # scattered phases lower the complex MAC
    assert list(c_real.table2().columns)[-1] == "MAC (real shapes)"
    assert list(c_cplx.table2().columns)[-1] == "MAC (complex shapes)"
    assert c_real.to_dict()["mac_of"] == "real shapes" and c_cplx.to_dict()["mac_of"] == "complex shapes"
    # real shapes give the same MAC either way, and the label says real
    r = ModeSet(test.frequency_hz, test.damping_ratio, real, test.dofs)
    assert correlate(r, fe, shapes="complex").mac == pytest.approx(c_real.mac, abs=1e-14)
    assert correlate(r, fe, shapes="complex").shapes == "real"
    with pytest.raises(Exception, match="shapes: expected one of"):
        correlate(test, fe, shapes="both")


def test_cli_default_real_and_complex_on_request(capsys, tmp_path):
    test, fe = _sets()
    write(tmp_path / "test.uff", modes=test)
    write(tmp_path / "fe.uff", modes=fe)
    api = correlate(test, fe)
    argv = ["correlate", "--test", str(tmp_path / "test.uff"), "--fe", str(tmp_path / "fe.uff")]
    assert main([*argv, "--out", str(tmp_path / "real"), "--quiet"]) == 0
    out, _ = capsys.readouterr()
    assert "| MAC (real shapes) |" in out.splitlines()[0]
    csv = (tmp_path / "real" / "table2.csv").read_text().splitlines()[0]
    assert csv.endswith(",MAC (real shapes)")
    assert "MAC (real shapes)" in (tmp_path / "real" / "table2.md").read_text().splitlines()[0]
    first = out.splitlines()[2].split("|")
    assert float(first[-2]) == pytest.approx(api.mac[0, 0], abs=5e-4)  # the API's default MAC, 3 decimals
    assert main([*argv, "--complex-shapes"]) == 0
    out, _ = capsys.readouterr()
    assert "| MAC (complex shapes) |" in out.splitlines()[0]
    write(tmp_path / "real.uff", modes=ModeSet(test.frequency_hz, test.damping_ratio, test.real_shapes(), test.dofs))
    assert main(["correlate", "--test", str(tmp_path / "real.uff"), "--fe", str(tmp_path / "fe.uff"),
                 "--complex-shapes"]) == 0
    out, err = capsys.readouterr()
    assert "emacorr: warning: --complex-shapes:" in err and "the MAC is of real shapes" in err
    assert "| MAC (real shapes) |" in out.splitlines()[0]


def test_fit_writes_complex_shapes_on_request(capsys, tmp_path):
    from pathlib import Path

    from emacorr import read

    frf = str(Path(__file__).resolve().parents[2] / "measurements" / "data" / "housing_test_frf.uff")
    base = ["fit", frf, "--band", "600", "700", "--max-order", "20", "--quiet"]
    assert main([*base, "--out", str(tmp_path / "real.uff")]) == 0
    assert main([*base, "--complex-shapes", "--out", str(tmp_path / "complex.uff")]) == 0
    capsys.readouterr()
    assert not read(tmp_path / "real.uff").modes.is_complex
    assert read(tmp_path / "complex.uff").modes.is_complex
