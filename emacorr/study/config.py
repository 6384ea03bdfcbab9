"""Read and validate a study file (``STUDY.toml``) before any work.

:func:`load_study` parses the TOML, refuses unknown sections and keys, checks every value
against the stages' declared options (:mod:`emacorr.study.schema`), runs each stage's own
checks that need the input files (a band inside the data, an FE file with nodes, speeds the
casing modes cover ...) and returns a frozen :class:`Study`.  Every error is a
:class:`~emacorr.study.schema.StudyError` naming the study file and the key path.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .schema import StudyError, check_section

__all__ = ["Study", "check_out_dir", "load_study"]


@dataclass(frozen=True, eq=False)
class Study:
    """A validated study: the file, its folder and the resolved options of every section."""

    path: Path
    options: dict[str, dict[str, Any]]
    raw: dict
    #: facts the up-front checks learned from the input files (e.g. the FRFs' frequency range),
    #: for the checks of later stages
    probe: dict = field(default_factory=dict)

    @property
    def folder(self) -> Path:
        return self.path.parent

    def where(self, section: str, key: str) -> str:
        """``STUDY.toml: section.key`` for error messages."""
        return f"{self.path}: {section}.{key}"

    def given(self, section: str, key: str) -> bool:
        """True when the study file sets ``section.key`` itself (not a default)."""
        return key in self.raw.get(section, {})


def load_study(path: str | os.PathLike, *, check_inputs: bool = True) -> Study:
    """Parse and validate ``path``; ``check_inputs=False`` skips the checks that read input files."""
    from .stages import all_stages

    p = Path(path)
    if p.is_dir():
        raise StudyError(f"{p}: is a folder; expected a study file (TOML), e.g. {p / 'study.toml'}")
    if not p.is_file():
        raise StudyError(f"{p}: study file not found")
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise StudyError(f"{p}: not a text file ({exc.reason})") from None
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{p}: not valid TOML: {exc}") from None
    stages = all_stages()
    sections: dict[str, tuple] = {}
    for st in stages:
        sections.update(st.sections)
    unknown = [k for k in raw if k not in sections]
    if unknown:
        kind = "section" if isinstance(raw[unknown[0]], dict) else "top-level key"
        raise StudyError(f"{p}: {unknown[0]}: unknown {kind}; expected sections {list(sections)}")
    base = p.resolve().parent
    options = {name: check_section(p, name, raw.get(name, {}), opts, base) for name, opts in sections.items()}
    study = Study(p.resolve() if p.is_absolute() else p, options, raw)
    if check_inputs:
        for st in stages:
            if st.check is not None:
                st.check(study)
    return study


def check_out_dir(out: str | os.PathLike, *, option: str = "--out") -> Path:
    """The output folder must be a folder we can create or write; nothing is created here."""
    d = Path(out)
    probe = d
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe != d and not probe.is_dir():
        raise StudyError(f"{option} {d}: cannot create the folder: {probe} is not a folder")
    if probe == d and not d.is_dir():
        raise StudyError(f"{option} {d}: exists and is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise StudyError(f"{option} {d}: folder {probe} is not writable")
    return d
