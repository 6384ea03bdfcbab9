"""``emacorr convert IN... OUT [--format uff|uff-binary|csv]``: convert between UFF ASCII, UFF binary and CSV.

The output format follows the extension of OUT (.uff/.unv ASCII, .ufb binary
58b, .csv) unless ``--format`` says otherwise.  Several inputs are merged
first (a data file and its geometry file).  The output is written atomically:
a failed conversion leaves no file behind.
"""

from __future__ import annotations

import logging

__all__ = ["add_parser", "run"]

log = logging.getLogger("emacorr")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "convert",
        help="convert FRF / mode / geometry / time files between UFF ASCII, UFF binary and CSV",
        description="Read IN (several are merged) and write OUT; format by OUT's extension or --format.",
    )
    p.add_argument("inputs", nargs="+", metavar="IN", help="input file(s)")
    p.add_argument("output", metavar="OUT", help="output file")
    p.add_argument("--format", choices=("uff", "uff-binary", "csv"), default=None, help="output format")
    from ._common import add_text_options

    add_text_options(p)
    p.set_defaults(func=run)


#: the output extensions ``convert`` tells the format from (else ``--format``)
OUT_SUFFIXES = {".uff": "UFF ASCII", ".unv": "UFF ASCII", ".uf": "UFF ASCII", ".ufb": "UFF binary 58b",
                ".frf": "UFF binary 58b", ".csv": "CSV", ".txt": "CSV"}


def run(args) -> int:
    from pathlib import Path

    from ..errors import ParameterError
    from ..io import read_many, write

    out = Path(args.output)
    if any(Path(i).resolve() == out.resolve() for i in args.inputs):
        raise ParameterError(f"convert: output {out} is also an input; choose another file name")
    from ._common import check_out_file, text_read_options

    if out.is_dir():
        raise ParameterError(f"OUT {out}: is a folder; expected a file name such as {out / 'data.uff'}")
    try:
        check_out_file(out, option="OUT", suffixes=None if args.format else OUT_SUFFIXES)
    except ParameterError as exc:
        raise ParameterError(f"{exc} (or give the format with --format)") from None
    opts = text_read_options(args.inputs, args)
    c = read_many(args.inputs, **opts)
    if all(x is None for x in (c.frf, c.modes, c.geometry, c.time)):
        what = f" (only {c.spectra.kind} spectra, which the writers do not take)" if c.spectra is not None else ""
        raise ParameterError(f"convert: {', '.join(args.inputs)} hold no FRFs, modes, geometry or time data{what}")
    write(out, frf=c.frf, modes=c.modes, geometry=c.geometry, time=c.time, format=args.format)
    held = [n for n, v in (("FRFs", c.frf), ("modes", c.modes), ("geometry", c.geometry), ("time data", c.time)) if v is not None]
    log.info("%s holds %s", out, ", ".join(held))
    from ._common import report_written

    report_written(args, [out])
    return 0
