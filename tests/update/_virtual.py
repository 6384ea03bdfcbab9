"""Helpers shared by the update tests: the virtual test's own recipe (measurements/make_virtual_test.py)."""

from __future__ import annotations

import importlib.util
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


@cache
def virtual_test_module():
    spec = importlib.util.spec_from_file_location("make_virtual_test", ROOT / "measurements" / "make_virtual_test.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
