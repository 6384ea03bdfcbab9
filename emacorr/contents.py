"""FileContents: what one file (or several merged files) holds."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .errors import DimensionError
from .frf import FRFSet
from .geometry import Geometry
from .modes import ModeSet
from .timedata import SpectrumSet, TimeSet

__all__ = ["FileContents"]


@dataclass(frozen=True)
class FileContents:
    """The result of :func:`emacorr.read`: each field is ``None`` where the file holds none.

    ``coherence`` is kept inside ``frf`` when it matches an FRF set; a file of
    coherence alone gives ``spectra`` of kind "coherence".  ``skipped`` lists
    (record index, dataset type) pairs that were not understood and were skipped
    with a warning.  ``unread`` holds, for a lenient read (``emacorr.read(path,
    lenient=True)``), one message per record that could not be read; a strict
    read raises instead, so it is empty there.
    """

    frf: FRFSet | None = None
    geometry: Geometry | None = None
    modes: ModeSet | None = None
    time: TimeSet | None = None
    spectra: SpectrumSet | None = None
    sources: tuple[str, ...] = ()
    skipped: tuple[tuple[int, int], ...] = field(default=())
    unread: tuple[str, ...] = field(default=())

    def merge(self, other: FileContents) -> FileContents:
        """Merge two files' contents, as a data file with its geometry file.

        Geometries are merged node by node; two files that both hold FRFs (or
        modes, or time data) must share the axis and are joined along the
        response axis.
        """
        def join(a, b, how):
            if a is None:
                return b
            if b is None:
                return a
            return how(a, b)

        def frf_join(a: FRFSet, b: FRFSet) -> FRFSet:
            try:
                out = FRFSet.concat_responses([a, b])
            except DimensionError as exc:
                raise DimensionError(f"cannot merge FRFs of {self.sources} and {other.sources}: {exc}") from exc
            twice = sorted(set(a.responses.labels()) & set(b.responses.labels()))
            if twice:
                raise DimensionError(
                    f"cannot merge FRFs of {self.sources} and {other.sources}: both hold response "
                    f"{', '.join(twice[:5])}{' ...' if len(twice) > 5 else ''} for the same references "
                    f"{', '.join(a.references.labels())} (the merged set would hold the same FRF twice; files without "
                    "DOFs, such as one-complex-per-line text, are all numbered alike: convert them one at a time)")
            return out

        def time_join(a: TimeSet, b: TimeSet) -> TimeSet:
            return TimeSet.stack([a, b])

        def modes_join(a: ModeSet, b: ModeSet) -> ModeSet:
            raise DimensionError(
                f"cannot merge two mode sets ({self.sources} and {other.sources}); read them separately"
            )

        def spectra_join(a, b):
            raise DimensionError(f"cannot merge two spectrum sets ({self.sources} and {other.sources})")

        return replace(
            self,
            frf=join(self.frf, other.frf, frf_join),
            geometry=join(self.geometry, other.geometry, lambda a, b: a.merge(b)),
            modes=join(self.modes, other.modes, modes_join),
            time=join(self.time, other.time, time_join),
            spectra=join(self.spectra, other.spectra, spectra_join),
            sources=self.sources + other.sources,
            skipped=self.skipped + other.skipped,
            unread=self.unread + other.unread,
        )
