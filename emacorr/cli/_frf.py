"""``emacorr frf TIME_FILE --input CHANNEL --output CHANNEL... [--estimator H1|H2|Hv] [--out frf.uff] [--json]``.

Estimates FRFs (with coherence) from time data by Welch averaging; overloads
(and, with ``--input-window force``, double hits) are reported as warnings on
stderr naming the channel and the time.  ``--out`` writes the FRFs (UFF 58 or
58b, or CSV, by extension) atomically.  ``--json`` prints ONE object::

    {"frf": {"count", "n_lines", "df_hz", "f_min_hz", "f_max_hz", "kind", "estimator",
             "n_averages", "responses", "references"},
     "coherence": {"mean", "min", "median"}, "out": path or null, "written": [paths]}
"""

from __future__ import annotations

import logging

__all__ = ["add_parser", "run"]

log = logging.getLogger("emacorr")

#: what ``--out`` of ``frf`` takes
FRF_FILE_SUFFIXES = {".uff": "UFF 58 ASCII", ".unv": "UFF 58 ASCII", ".ufb": "UFF 58b binary", ".csv": "CSV table"}


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "frf",
        help="estimate FRFs (H1/H2/Hv) and coherence from time data",
        description="Welch-averaged FRF estimation from a time file (HDF5, UFF 58 time records, CSV).",
    )
    p.add_argument("time_file", metavar="TIME_FILE", help="file holding the time channels")
    p.add_argument("--input", action="append", required=True, metavar="CHANNEL",
                   help="force channel (name or index); repeat for several references")
    p.add_argument("--output", nargs="+", required=True, metavar="CHANNEL", help="response channel(s)")
    p.add_argument("--estimator", choices=("H1", "H2", "Hv"), default="H1", help="FRF estimator (default H1)")
    p.add_argument("--df-hz", type=float, default=None, help="line spacing (sets the segment length)")
    p.add_argument("--n-fft", type=int, default=None, help="segment length in samples (alternative to --df-hz)")
    p.add_argument("--overlap", type=float, default=0.5, help="segment overlap fraction (default 0.5)")
    p.add_argument("--window", default="hann", choices=("hann", "flattop", "rect", "exponential"),
                   help="response window (default hann)")
    p.add_argument("--input-window", default=None, choices=("hann", "flattop", "rect", "exponential", "force"),
                   help="force window (default: as --window); 'force' also enables double-hit detection")
    p.add_argument("--exp-end", type=float, default=0.01, help="exponential window value at the segment end")
    p.add_argument("--f-max-hz", type=float, default=None, help="drop lines above this frequency")
    p.add_argument("--kind", choices=("receptance", "mobility", "accelerance"), default=None,
                   help="FRF kind (default from the response unit)")
    p.add_argument("--response-dofs", nargs="+", default=None, metavar="LABEL",
                   help="DOF labels of the --output channels, e.g. 2:+Z (default: from the file, else scalar)")
    p.add_argument("--reference-dofs", nargs="+", default=None, metavar="LABEL",
                   help="DOF labels of the --input channels, e.g. 1:+Z")
    p.add_argument("--out", default=None, metavar="FILE", help="write the FRFs (.uff/.unv, .ufb, .csv)")
    p.add_argument("--json", action="store_true", help="print ONE JSON object on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import read
    from ..ema.estimate import estimate_frf
    from ..errors import ParameterError
    from ._common import check_out_file, emit_json, report_written, warn

    check_out_file(args.out, option="--out", suffixes=FRF_FILE_SUFFIXES)
    c = read(args.time_file)
    if c.time is None:
        raise ParameterError(f"{args.time_file}: holds no time data (found FRFs/modes/geometry only); "
                             f"emacorr frf needs time signals")
    nyquist = c.time.sample_rate_hz / 2.0
    if args.f_max_hz is not None and args.f_max_hz > nyquist:
        warn(f"--f-max-hz {args.f_max_hz:g}: above the Nyquist frequency of {args.time_file} "
             f"({c.time.sample_rate_hz:g} samples/s); the FRFs end at {nyquist:g} Hz")
    frf = estimate_frf(
        c.time,
        inputs=args.input,
        outputs=args.output,
        estimator=args.estimator,
        n_fft=args.n_fft,
        df_hz=args.df_hz,
        overlap=args.overlap,
        window=args.window,
        input_window=args.input_window,
        exp_end=args.exp_end,
        kind=args.kind,
        f_max_hz=args.f_max_hz,
        response_dofs=_dofs(args.response_dofs, "--response-dofs"),
        reference_dofs=_dofs(args.reference_dofs, "--reference-dofs"),
    )
    if args.out:
        from ..io import write

        write(args.out, frf=frf)
    written = report_written(args, [args.out] if args.out else [])
    summary = frf_summary(frf, c.time, estimator=args.estimator, overlap=args.overlap, out=args.out)
    if args.json:
        emit_json({**summary, "written": written})
    else:
        print(f"{frf}: {args.estimator}, {summary['frf']['n_averages']} averages, "
              f"mean coherence {summary['coherence']['mean']:.3f}")
    return 0


def _dofs(labels, option: str):
    """DOF labels of an option -> Dofs (None passes); a bad label's error names the option."""
    from .. import Dofs
    from ..errors import EmacorrError

    if not labels:
        return None
    try:
        return Dofs.from_labels(labels)
    except EmacorrError as exc:
        raise type(exc)(f"{option}: {exc}") from None


def frf_summary(frf, time=None, *, estimator: str | None = None, overlap: float = 0.5, out=None) -> dict:
    """The ``--json`` object of ``emacorr frf`` (also the study's frf stage summary).

    ``time`` is the time data the FRFs were estimated from (None: FRFs read from a file,
    then ``estimator`` and ``n_averages`` are null); ``coherence`` is null without coherence.
    """
    import numpy as np

    df = float(frf.frequency_hz[1] - frf.frequency_hz[0]) if frf.n_lines > 1 else 0.0
    n_avg = None
    if time is not None:
        n_fft = int(round(time.sample_rate_hz / df)) if df else 0
        step = max(1, int(round(n_fft * (1 - overlap))))
        n_avg = int(max(1, (time.n_samples - n_fft) // step + 1)) if n_fft else 1
    coh = frf.coherence
    return {
        "frf": {
            "count": int(frf.shape[0] * frf.shape[1]),
            "n_lines": int(frf.n_lines),
            "df_hz": df,
            "f_min_hz": float(frf.frequency_hz[0]),
            "f_max_hz": float(frf.frequency_hz[-1]),
            "kind": frf.kind,
            "estimator": estimator,
            "n_averages": n_avg,
            "responses": frf.responses.labels(),
            "references": frf.references.labels(),
        },
        "coherence": None if coh is None else {"mean": float(np.mean(coh)), "min": float(np.min(coh)),
                                                "median": float(np.median(coh))},
        "out": None if out is None else str(out),
    }
