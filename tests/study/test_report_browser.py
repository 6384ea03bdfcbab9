"""report.html opened in a real headless browser (Chromium from Debian's packages, installed by
.ci/run through .ci/apt-packages.txt): the rendered DOM holds Table 2 with the numbers of
table2.csv, every embedded picture decodes, nothing is loaded from outside the file, and a
screenshot of the page is not blank.

Oracles: table2.csv (full precision, written by the correlate stage) against the DOM the
browser built (rounded for display: a cell must lie within half a unit of its last digit);
PIL decoding each base64 PNG; the screenshot's pixel statistics.
"""

from __future__ import annotations

import base64
import io
import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pandas as pd
import pytest
from PIL import Image

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (.ci/apt-packages.txt)")]

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars"]


def _chromium(tmp_path, *args, timeout=180):
    profile = tmp_path / f"profile-{len(list(tmp_path.glob('profile-*')))}"
    r = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, timeout=timeout)
    assert r.returncode == 0, r.stderr[-2000:]
    return r


class _DOM(HTMLParser):
    """Rows of every table (by id), image sources and external references of the rendered DOM."""

    def __init__(self):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.images: list[str] = []
        self.external: list[str] = []
        self._table = None
        self._cell = None
        self._row = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = a.get("id") or f"anon{len(self.tables)}"
            self.tables[self._table] = []
        elif tag == "tr" and self._table:
            self._row = []
            self.tables[self._table].append(self._row)
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []
        elif tag == "img":
            self.images.append(a.get("src", ""))
        for k in ("src", "href"):
            v = a.get(k) or ""
            if v and not v.startswith(("data:", "#")):
                self.external.append(f"<{tag} {k}={v[:80]}>")

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr":
            self._row = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def dom(clean_run, tmp_path_factory):
    _study, out, _ = clean_run
    tmp = tmp_path_factory.mktemp("chromium")
    r = _chromium(tmp, "--dump-dom", (out / "report.html").as_uri())
    p = _DOM()
    p.feed(r.stdout.decode("utf-8"))
    return p


def test_dom_table2_is_table2_csv(dom, clean_run):
    _study, out, _ = clean_run
    csv = pd.read_csv(out / "table2.csv")
    rows = dom.tables["table2"]
    assert rows[0] == list(csv.columns)
    body = rows[1:]
    assert len(body) == len(csv) > 0
    for r, (_, want) in zip(body, csv.iterrows()):
        for cell, col in zip(r, csv.columns):
            x = float(want[col])
            decimals = len(cell.split(".")[1]) if "." in cell else 0
            assert abs(float(cell) - x) <= 0.5 * 10.0**-decimals + 1e-12, (col, cell, x)
            if col.startswith("MAC"):
                assert decimals == 3
            if col.endswith("mode"):
                assert cell == str(int(x))


def test_every_picture_decodes_and_nothing_is_external(dom):
    assert dom.external == []
    assert len(dom.images) >= 12  # geometry, FRFs, stabilization, CMIF, overlay, FE mesh, MAC, freqs, 3 pairs, sim
    for src in dom.images:
        head, data = src.split(",", 1)
        assert head == "data:image/png;base64"
        im = Image.open(io.BytesIO(base64.b64decode(data, validate=True)))
        im.load()
        assert im.width > 100 and im.height > 100
        assert np.asarray(im.convert("L")).std() > 5  # a picture, not a flat rectangle


def test_report_sections(dom, clean_run):
    _study, out, _ = clean_run
    html = (out / "report.html").read_text()
    for sid in ("run", "test", "fit", "fe", "correlation", "shapes", "selection", "simulation"):
        assert f'id="{sid}"' in html, sid
    assert "modes" in dom.tables and "selection" in dom.tables and "simulation" in dom.tables
    # the inputs table names every input with its sha256
    import hashlib

    from ._util import DATA

    sha = hashlib.sha256((DATA / "housing_test_frf.uff").read_bytes()).hexdigest()
    assert sha in html


def test_screenshot_is_not_blank(clean_run, tmp_path):
    _study, out, _ = clean_run
    shot = tmp_path / "report.png"
    _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1280,2000", (out / "report.html").as_uri())
    g = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert g.shape == (2000, 1280)
    assert g.std() > 20
    assert (g < 200).mean() > 0.02  # text, tables and pictures, not an empty white page
