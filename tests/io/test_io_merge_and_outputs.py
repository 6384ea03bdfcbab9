"""Merging several inputs and writing outputs as a user combines them (outside review, 2026-12-22)."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from emacorr._atomic import atomic_write_text
from emacorr.errors import DimensionError, EmacorrFileError, EmacorrWarning
from emacorr.io import read, read_many, write

DATA = Path(__file__).resolve().parents[1] / "data" / "pyuff"
TXT1, TXT2 = DATA / "meas_point_1.txt", DATA / "meas_point_2.txt"
GEOM = DATA / "TestLab 161 164 18 15 82.uff"


def test_two_files_holding_the_same_frf_are_not_merged_into_duplicate_dofs():
    # plain text carries no DOFs: both files read as response 1:S / reference 0:S; the merged set
    # would hold one FRF twice (a universal file of it is then refused by the reader)
    with pytest.raises(DimensionError, match=r"both hold response 1:S for the same references 0:S"):
        read_many([TXT1, TXT2], df_hz=1.0)


def test_the_text_line_spacing_applies_to_the_text_file_beside_its_geometry_file():
    c = read_many([TXT1, GEOM], df_hz=1.0)
    assert c.frf.frequency_hz[1] == 1.0 and len(c.frf.frequency_hz) == 1001  # 1001 values in the file
    assert c.geometry.n_nodes == 36


def test_csv_output_says_it_drops_the_elements(tmp_path):
    g = read(DATA / "2411 and 2414.uff").geometry
    n_el = sum(len(b) for b in g.elements)
    assert n_el > 0
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        write(tmp_path / "g.csv", geometry=g)
    msgs = [str(x.message) for x in w if issubclass(x.category, EmacorrWarning)]
    assert any(f"{n_el} elements are not written to CSV" in m for m in msgs)
    assert read(tmp_path / "g.csv").geometry.n_nodes == g.n_nodes


def test_an_output_name_that_is_a_folder_is_refused_naming_it(tmp_path):
    (tmp_path / "adir.uff").mkdir()
    with pytest.raises(EmacorrFileError, match=r"adir\.uff: is a folder; expected a file name"):
        atomic_write_text(tmp_path / "adir.uff", "x")
    assert [p.name for p in tmp_path.iterdir()] == ["adir.uff"]  # no temporary file left
