"""Regenerate docs/data/operating/: the bundled virtual operating measurement of the as-built housing
(measurements/data/operating_asbuilt.h5) against the nominal model's prediction.

    .venv/bin/python docs/make_operating_comparison.py      # about 2 minutes (a 12-speed sweep)

Runs, in a temporary folder, ``emacorr simulate --speeds 500:6000:500 --revolutions 4 --out SIM
--time-histories`` (the default rig: the NASA rig in the nominal FE housing) and then ``emacorr compare
--measured measurements/data/operating_asbuilt.h5 --predicted SIM --overlay-speeds 1500,5500 --out
docs/data/operating``; keeps the table (comparison.md, comparison.csv) and a few of the pictures.
docs/operating.md quotes comparison.md; tests/e2e/test_bundled_operating.py checks that the quotes are
in it and that its measured column is what the bundled file gives.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "data" / "operating"
PREDICTED = "emacorr simulate --speeds 500:6000:500 --revolutions 4 --time-histories (nominal model)"
KEEP = ("comparison.md", "comparison.csv", "orders_acc_end.png", "orders_acc_top.png", "overlay_1500rpm.png",
        "overlay_5500rpm.png", "colourmap_acc_top.png")


def main() -> int:
    py = [sys.executable, "-m", "emacorr"]
    with tempfile.TemporaryDirectory() as tmp:
        sim, cmp = Path(tmp) / "sim", Path(tmp) / "cmp"
        subprocess.run([*py, "simulate", "--speeds", "500:6000:500", "--revolutions", "4", "--out", str(sim),
                        "--time-histories", "--quiet"], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
        subprocess.run([*py, "compare", "--measured", "measurements/data/operating_asbuilt.h5", "--predicted",
                        str(sim), "--overlay-speeds", "1500,5500", "--out", str(cmp), "--quiet"], check=True,
                       cwd=ROOT, stdout=subprocess.DEVNULL)
        OUT.mkdir(parents=True, exist_ok=True)
        for name in KEEP:
            shutil.copyfile(cmp / name, OUT / name)
            print(f"wrote {OUT / name}")
        md = OUT / "comparison.md"  # name the prediction by how it was made, not by the temporary folder
        md.write_text(md.read_text().replace(str(sim / "time_histories.h5"), PREDICTED))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
