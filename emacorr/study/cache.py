"""The study cache: one folder per (stage, key) under ``DIR/cache/``, made atomically.

A stage's key is the SHA-256 of a canonical JSON document holding the stage name, the
emacorr version, a fingerprint of the installed package's code and data, the stage's options
(file options by their content's SHA-256 and suffix, not their path), the content hashes of
the files it reads implicitly, and the keys of the entries it reads.  So a changed input,
option or upstream result gives a new key, and a moved study folder does not.

An entry is built in ``DIR/cache/.tmp-*`` and renamed to ``<stage>-<key>`` only once every file
and ``manifest.json`` are written: a run killed at any moment leaves either a complete entry
or a temporary folder that the next run removes.  One run at a time holds ``DIR/cache/.lock``.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import shutil
import tempfile
import time
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import Any

from ..errors import EmacorrFileError
from .stage import Entry

__all__ = ["Cache", "code_fingerprint", "file_sha256", "key_of"]


def file_sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


@cache
def code_fingerprint() -> str:
    """SHA-256 over the package's Python files, templates and bundled data (names and bytes)."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        if p.is_file() and p.suffix in (".py", ".toml", ".j2", ".html", ".css", ".json") and "__pycache__" not in p.parts:
            h.update(str(p.relative_to(root)).encode())
            h.update(p.read_bytes())
    return h.hexdigest()


def _canonical(obj: Any) -> Any:
    """Options with paths replaced by their content hash, tuples as lists."""
    if isinstance(obj, Path):
        return {"file_sha256": file_sha256(obj), "suffix": obj.suffix.lower()}
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    return obj


def key_of(stage: str, options: dict, inputs: list[Path], upstream: dict[str, str]) -> str:
    from .. import __version__

    doc = {"stage": stage, "emacorr": __version__, "code": code_fingerprint(), "options": _canonical(options),
           "inputs": [_canonical(p) for p in inputs], "upstream": dict(sorted(upstream.items()))}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, allow_nan=False).encode()).hexdigest()


class Cache:
    """The entries under ``root`` (``DIR/cache``)."""

    def __init__(self, root: Path):
        self.root = Path(root)

    def folder(self, stage: str, key: str) -> Path:
        return self.root / f"{stage}-{key[:24]}"

    def lookup(self, stage: str, key: str) -> Entry | None:
        f = self.folder(stage, key)
        if not (f / "manifest.json").is_file():
            return None
        try:
            e = Entry.open(f)
        except (OSError, ValueError, KeyError):
            return None
        if e.key != key or e.stage != stage:
            return None
        with contextlib.suppress(OSError):
            os.utime(f)  # last use, for prune()
        return e

    def prune(self, current: dict[str, str], keep: int) -> list[str]:
        """Remove the entries of the stages in ``current`` ({stage: key}) beyond the current one and the
        ``keep`` most recently used others of that stage; returns the names removed.  Call it with the
        cache held (:meth:`locked`)."""
        if keep < 0:
            raise ValueError(f"keep: expected >= 0, found {keep}")
        removed = []
        for stage, key in current.items():
            mine = self.folder(stage, key).name
            others = [p for p in self.root.glob(f"{stage}-*") if p.is_dir() and p.name != mine
                      and (p / "manifest.json").is_file()]
            others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
            for p in others[keep:]:
                old = self.root / f".old-{p.name}-{os.getpid()}"
                try:
                    os.rename(p, old)  # out of sight at once; the removal may take a while
                except OSError:
                    continue
                shutil.rmtree(old, ignore_errors=True)
                removed.append(p.name)
        return removed

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold the cache for one run; leftovers of killed runs are removed once it is held."""
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise EmacorrFileError(f"{self.root}: cannot create the cache folder ({exc.strerror or exc})") from exc
        with open(self.root / ".lock", "w") as fh:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise EmacorrFileError(f"{self.root}: another 'emacorr study' run is using this cache; "
                                       f"wait for it or use another --out") from None
            for p in self.root.glob(".tmp-*"):
                shutil.rmtree(p, ignore_errors=True)
            for p in self.root.glob(".old-*"):
                shutil.rmtree(p, ignore_errors=True)
            yield

    @contextlib.contextmanager
    def build(self, stage: str, key: str) -> Iterator[Path]:
        """A temporary folder for a new entry; :meth:`commit` turns it into the entry."""
        tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{stage}-", dir=self.root))
        try:
            yield tmp
        finally:
            shutil.rmtree(tmp, ignore_errors=True)  # no-op after a commit (the folder was renamed)

    def commit(self, tmp: Path, stage: str, key: str, summary: dict, elapsed_s: float) -> Entry:
        from .. import __version__

        files = sorted(str(p.relative_to(tmp)) for p in tmp.rglob("*") if p.is_file())
        manifest = {"stage": stage, "key": key, "emacorr": __version__, "summary": summary, "files": files,
                    "elapsed_s": elapsed_s, "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        text = json.dumps(manifest, indent=1, allow_nan=False)
        with open(tmp / "manifest.json", "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        final = self.folder(stage, key)
        if final.exists():  # --force: swap the old entry out; a kill between the renames leaves none
            old = self.root / f".old-{final.name}-{os.getpid()}"
            os.rename(final, old)
            os.rename(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, final)
        return Entry.open(final)
