"""docs/correlate.md's quick start runs as written (issue #17 item 7: "docs/correlate.md's example must run").

Oracle: the document itself -- its commands exit 0, its Python prints Table 2 with the header it
names, and `write_tables(..., "out")` leaves the four files it lists.  Run in a scratch folder
holding a link to the repository's measurements/, so the relative paths resolve as written.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
from pathlib import Path

import pytest

from emacorr.cli import main

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "correlate.md").read_text(encoding="utf-8")


def _quick_start() -> str:
    return DOC[DOC.index("## Quick start"):DOC.index("`--json` prints one object:")]


@pytest.mark.slow
def test_correlate_quick_start_runs_as_written(tmp_path, monkeypatch, capsys):
    (tmp_path / "measurements").symlink_to(ROOT / "measurements")
    monkeypatch.chdir(tmp_path)
    text = _quick_start()
    sh = [ln.strip() for b in re.findall(r"```sh\n(.*?)```", text, re.S) for ln in b.splitlines() if ln.strip()]
    assert len(sh) == 2 and sh[0].startswith("emacorr fit ") and sh[1].startswith("emacorr correlate ")
    assert main([*shlex.split(sh[0])[1:], "--quiet"]) == 0
    assert (tmp_path / "test_modes.uff").exists()
    (code,) = re.findall(r"```python\n(.*?)```", text, re.S)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "docs/correlate.md", "exec"), {})
    assert "MAC (real shapes)" in out.getvalue() and "Difference (%)" in out.getvalue()
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["table2.csv", "table2.html", "table2.md",
                                                                    "table2.tex"]
    capsys.readouterr()
    assert main([*shlex.split(sh[1])[1:], "--quiet"]) == 0
    assert (tmp_path / "report" / "table2.csv").exists() and (tmp_path / "report" / "mac.png").exists()
    # the synopsis names only options the commands have
    synopsis = re.findall(r"```\n(emacorr correlate.*?)```", text, re.S)[0]
    for cmd in ("correlate", "select"):
        rc = main([cmd, "--help"])
        helptext = capsys.readouterr().out
        assert rc == 0
        block = synopsis[synopsis.index(f"emacorr {cmd}"):]
        block = block[: block.index("emacorr select")] if cmd == "correlate" else block
        for opt in re.findall(r"--[a-z][a-z-]+", block):
            assert opt in helptext, (cmd, opt)
