"""The stage registry: the study's stages, in the order they run.

Adding a stage is one module in this package that defines ``STAGE`` (an
:class:`emacorr.study.stage.Stage`) and one entry in :data:`REGISTRY` at the place in the run
order where it belongs.  Its sections become valid in study files, its options are
validated up front, its outputs are cached, and its report sections appear in report.html
(see docs/study.md, "Adding a stage").
"""

from __future__ import annotations

import importlib
from functools import cache

from ..stage import Stage

__all__ = ["REGISTRY", "all_stages", "stage"]

#: module names inside emacorr.study.stages, in run order (the report comes last)
REGISTRY: tuple[str, ...] = ("frf", "fit", "fe", "correlate", "update", "select", "simulate", "operating", "report")


@cache
def all_stages() -> tuple[Stage, ...]:
    out = []
    for name in REGISTRY:
        st = importlib.import_module(f"{__name__}.{name}").STAGE
        if st.name != name:
            raise AssertionError(f"stage module {name} declares STAGE.name {st.name!r}")  # pragma: no cover
        out.append(st)
    return tuple(out)


def stage(name: str) -> Stage:
    for st in all_stages():
        if st.name == name:
            return st
    raise KeyError(name)
