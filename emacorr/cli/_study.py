"""``emacorr study STUDY.toml [--out DIR] [--force] [--until STAGE] [--keep-cache N] [--json]`` (and the global options).

Validates the whole study file first (unknown keys, types, files, bands, speeds; one
``emacorr: error:`` line naming the file and the key, exit 2, nothing written), then runs the
stages, reusing cached results under ``DIR/cache/``.  ``--json`` prints ONE object::

    {"stages": {STAGE: {"summary": <the sub-command's JSON>, "elapsed_s", "cached"}},
     "report": "<DIR/report.html>", "table2_csv": "<DIR/table2.csv>", "written": [...], "elapsed_s",
     "cache_pruned": [entry folders removed]}

After the run each stage's cache keeps the entry this run used and the ``--keep-cache`` (3) most
recently used others; older entries are removed (the cache no longer grows without bound).
"""

from __future__ import annotations

import logging
import sys

__all__ = ["add_parser", "run"]

log = logging.getLogger("emacorr")


def add_parser(subparsers) -> None:
    from ..study.stages import REGISTRY

    p = subparsers.add_parser(
        "study",
        help="run a whole study (test -> fit -> FE -> Table 2 -> reduced set -> simulation) from a study file",
        description="Run the study described by STUDY.toml (docs/study.md): FRFs, modal fit, FE modes (solved "
        "once), correlation and Table 2, reduced mode set, simulation, and one self-contained HTML report. "
        "Stage results are cached under DIR/cache/ and reused when nothing they depend on changed.",
    )
    p.add_argument("study_file", metavar="STUDY.toml", help="the study file")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default: STEM-out in the current folder, e.g. nasa_rig_study-out)")
    p.add_argument("--force", action="store_true", help="rerun every stage (ignore the cache)")
    p.add_argument("--until", choices=REGISTRY, default=None, metavar="STAGE",
                   help=f"stop after this stage ({', '.join(REGISTRY)})")
    p.add_argument("--keep-cache", type=int, default=None, metavar="N",
                   help="cache entries kept per stage besides the ones this run used (default 3: earlier options "
                        "one may return to); older ones are removed after the run")
    p.add_argument("--json", action="store_true", help="print ONE JSON object on stdout")
    p.set_defaults(func=run)


def default_out(study_file: str):
    from pathlib import Path

    p = Path(study_file)
    return Path(f"{p.stem}-out")


def run(args) -> int:
    from ..study import load_study, run_study
    from ..study.config import check_out_dir
    from ._common import emit_json, report_written

    out = args.out if args.out is not None else default_out(args.study_file)
    study = load_study(args.study_file)  # every check that can fail before any work
    check_out_dir(out)
    from ..errors import ParameterError
    from ..study.runner import KEEP_CACHE

    keep = KEEP_CACHE if args.keep_cache is None else args.keep_cache
    if keep < 0:
        raise ParameterError(f"--keep-cache: expected a number of entries >= 0, found {keep}")
    result = run_study(study, out, force=args.force, until=args.until, keep_cache=keep)
    result["written"] = report_written(args, result["written"])
    if args.json:
        emit_json(result)
    else:
        for name, s in result["stages"].items():
            print(f"{name:10s} {'cached' if s['cached'] else 'ran':7s} {s['elapsed_s']:8.2f} s")
        print(f"done in {result['elapsed_s']:.1f} s")
    if result["report"] and not args.quiet:
        print(f"emacorr: report: {result['report']}", file=sys.stderr)
    return 0
