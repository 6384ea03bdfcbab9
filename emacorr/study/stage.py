"""What a study stage is: the declaration every stage module exports as ``STAGE``.

A stage reads its own study-file section(s), the cache entries of the stages it depends on,
and writes its outputs (arrays as ``.npz``, tables as CSV, pictures as PNG, mode files as UFF)
into a fresh folder that the runner turns into a cache entry.  ``run`` returns the stage's
summary: the JSON object its sub-command prints with ``--json``.  ``report`` turns a finished
entry into report sections.  See docs/study.md, "Adding a stage".
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .schema import Option

__all__ = ["Entry", "Stage", "StageContext"]


@dataclass(frozen=True)
class Entry:
    """A complete cache entry: its folder and its manifest (stage, key, summary, files)."""

    stage: str
    key: str
    folder: Path
    manifest: dict

    @property
    def summary(self) -> dict:
        return self.manifest["summary"]

    def path(self, name: str) -> Path:
        return self.folder / name

    def has(self, name: str) -> bool:
        return (self.folder / name).is_file()

    def files(self) -> list[str]:
        return list(self.manifest.get("files", []))

    @classmethod
    def open(cls, folder: Path) -> Entry:
        m = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
        return cls(m["stage"], m["key"], folder, m)


@dataclass(frozen=True)
class StageContext:
    """What ``Stage.run`` gets: the study, its options, the upstream entries and its output folder."""

    study: Any  # emacorr.study.config.Study
    out: Path  # the entry being built (a temporary folder)
    upstream: dict[str, Entry]

    def options(self, section: str) -> dict[str, Any]:
        return self.study.options[section]

    def entry(self, stage: str) -> Entry:
        return self.upstream[stage]


@dataclass(frozen=True)
class Stage:
    """One stage of the study.

    ``sections``: study-file sections this stage reads, each a tuple of :class:`Option`.
    ``depends``: stages whose entries ``run`` reads (their keys enter this stage's key);
    ``optional_depends``: stages read when they ran (not skipped by ``applies``), whose keys then
    enter this stage's key too.
    ``run(ctx) -> summary``; ``check(study)`` validates what needs the input files (before
    any stage runs); ``inputs(study)`` lists files read implicitly (bundled defaults) whose
    content enters the key; ``applies(study)`` is False when the stage has nothing to do for
    this study (skipped, not cached); ``report(entry, study, entries)`` -> list of
    :class:`emacorr.report.html.Section`; ``exports`` maps entry file names to names in the
    output folder (copied after every run); ``extra_key(study)`` returns options of other
    sections that this study's run of the stage reads (they enter its key).
    """

    name: str
    title: str
    sections: dict[str, tuple[Option, ...]]
    depends: tuple[str, ...]
    run: Callable[[StageContext], dict]
    check: Callable[[Any], None] | None = None
    inputs: Callable[[Any], list[Path]] | None = None
    applies: Callable[[Any], bool] | None = None
    report: Callable[..., list] | None = None
    exports: dict[str, str] = field(default_factory=dict)
    extra_key: Callable[[Any], dict] | None = None  # other sections' options that enter the key for this study
    optional_depends: tuple[str, ...] = ()
