"""Run a validated study: stages in registry order, each from the cache or computed, then exports.

:func:`run_study` returns the ``--json`` object of ``emacorr study``.  Every stage start and
finish is appended to ``DIR/stage_log.jsonl`` (one JSON object a line: ``run``, ``stage``,
``action`` = ``start`` | ``ran`` | ``cached``, ``key``, ``elapsed_s``), which is what the
cache tests read.  The files the stages export (report.html, table2.*, test_modes.uff,
reduced_modes.uff) are copied into ``DIR`` after every run; those of stages that did not run
in this invocation (``--until``) are removed, so ``DIR`` never mixes two states of the study.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import time
import uuid
from pathlib import Path

from .._atomic import atomic_path
from .._progress import progress_bar
from .cache import Cache, key_of
from .config import Study, check_out_dir
from .schema import StudyError
from .stage import Entry, Stage, StageContext
from .stages import all_stages

__all__ = ["plan", "run_study"]

log = logging.getLogger("emacorr")


def plan(study: Study, until: str | None = None) -> list[Stage]:
    """The stages this study runs, in order, up to and including ``until``."""
    stages = [s for s in all_stages() if s.applies is None or s.applies(study)]
    if until is not None:
        names = [s.name for s in all_stages()]
        if until not in names:
            raise StudyError(f"--until {until}: expected one of {names}")
        stop = names.index(until)
        stages = [s for s in stages if names.index(s.name) <= stop]
    return stages


def _key(st: Stage, study: Study, entries: dict[str, Entry]) -> str:
    deps = list(entries) if st.depends == ("*",) else list(st.depends)
    deps += [d for d in st.optional_depends if d in entries and d not in deps]
    missing = [d for d in deps if d not in entries]
    if missing:
        raise StudyError(f"stage {st.name} needs stage(s) {missing} first")  # pragma: no cover - registry order bug
    options = {sec: study.options[sec] for sec in st.sections}
    if st.extra_key is not None:
        options.update({f"extra:{k}": v for k, v in st.extra_key(study).items()})
    inputs = st.inputs(study) if st.inputs is not None else []
    return key_of(st.name, options, inputs, {d: entries[d].key for d in deps})


def _log(path: Path, **rec) -> None:
    rec["time"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(rec) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


#: cache entries kept per stage besides the current one (emacorr study --keep-cache)
KEEP_CACHE = 3


def run_study(study: Study, out: str | os.PathLike, *, force: bool = False, until: str | None = None,
              keep_cache: int | None = KEEP_CACHE) -> dict:
    """Run (or reuse) every stage of ``study`` into ``out``; returns the ``--json`` object.

    After the run, each stage's cache keeps the entry used now and the ``keep_cache`` most recently
    used others (earlier options one may return to); older ones are removed (``None``: none)."""
    t0 = time.perf_counter()
    out = check_out_dir(out)
    stages = plan(study, until)
    out.mkdir(parents=True, exist_ok=True)
    cache = Cache(out / "cache")
    run_id = uuid.uuid4().hex[:12]
    logfile = out / "stage_log.jsonl"
    entries: dict[str, Entry] = {}
    result: dict = {"stages": {}}
    with cache.locked(), progress_bar(desc="study", total=len(stages), unit="stage", leave=True) as bar:
        for st in stages:
            bar.set_description_str(f"study: {st.name}")
            ts = time.perf_counter()
            key = _key(st, study, entries)
            entry = None if force else cache.lookup(st.name, key)
            cached = entry is not None
            if entry is None:
                _log(logfile, run=run_id, stage=st.name, action="start", key=key)
                log.info("stage %s: running", st.name)
                with cache.build(st.name, key) as tmp:
                    summary = st.run(StageContext(study=study, out=tmp, upstream=dict(entries)))
                    entry = cache.commit(tmp, st.name, key, _jsonable(summary), time.perf_counter() - ts)
            elapsed = time.perf_counter() - ts
            _log(logfile, run=run_id, stage=st.name, action="cached" if cached else "ran", key=key, elapsed_s=elapsed)
            log.info("stage %s: %s in %.2f s", st.name, "from the cache" if cached else "ran", elapsed)
            entries[st.name] = entry
            result["stages"][st.name] = {"summary": entry.summary, "elapsed_s": elapsed, "cached": cached}
            bar.update(1)
        pruned = [] if keep_cache is None else cache.prune({n: e.key for n, e in entries.items()}, keep_cache)
    if pruned:
        log.info("cache: removed %d older entries (keeping %d per stage besides the current one)", len(pruned),
                 keep_cache)
    result["cache_pruned"] = pruned
    written = _export(out, entries)
    result["report"] = str(out / "report.html") if "report" in entries else None
    result["table2_csv"] = str(out / "table2.csv") if (out / "table2.csv").is_file() and "report" in entries else None
    result["written"] = [str(p) for p in written]
    result["elapsed_s"] = time.perf_counter() - t0
    return result


def _export(out: Path, entries: dict[str, Entry]) -> list[Path]:
    written = []
    for st in all_stages():
        for src, dst in st.exports.items():
            target = out / dst
            if st.name in entries and entries[st.name].has(src):
                with atomic_path(target) as tmp:
                    shutil.copyfile(entries[st.name].path(src), tmp)
                written.append(target)
            elif target.exists():
                target.unlink()  # from an earlier invocation that ran further: not this state of the study
    return written


def _jsonable(obj):
    from ..cli._common import to_jsonable

    return to_jsonable(obj)
