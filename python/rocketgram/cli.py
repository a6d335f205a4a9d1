"""The ``python -m rocketgram`` command line: argparse subcommands.

- ``render``: a results file of ``rocketgram nomograms`` to a PDF (contents page, one A4
  page per motor) and optionally PNGs.

Each subcommand is an ``add_<name>(subparsers)`` function that registers its parser and sets
``func`` to a ``run_<name>(args) -> int``; :func:`main` dispatches and turns rocketgram's
errors into one line on stderr and exit status 1.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

from rocketgram._core import NomogramRecord, Results, open_results
from rocketgram.exceptions import RocketgramError

__all__ = ["add_render", "build_parser", "main", "run_render", "select"]


def select(
    results: Results, motors: Sequence[str], manufacturer: str | None = None
) -> list[NomogramRecord]:
    """The records named by ``motors`` (designations or common names), in file order and
    without duplicates; all records (of ``manufacturer``, if given) when ``motors`` is empty.

    Raises
    ------
    MotorLookupError
        A name matches no record, or several.
    """
    if not motors:
        if manufacturer is None:
            return list(results)
        want = manufacturer.lower()
        chosen = [
            r
            for r in results
            if want in (r.manufacturer.lower(), r.manufacturer_abbrev.lower())
        ]
        if not chosen:
            from rocketgram.exceptions import MotorLookupError

            makers = sorted({r.manufacturer for r in results})
            raise MotorLookupError(
                f"no record of manufacturer `{manufacturer}` in {results.path}; "
                f"it holds: {', '.join(makers)}"
            )
        return chosen
    found = {results.find(m, manufacturer=manufacturer).index for m in motors}
    return [results[i] for i in sorted(found)]


def add_render(subparsers: Any) -> None:
    """Registers ``render``."""
    p = subparsers.add_parser(
        "render",
        help="draw the nomograms of a results file into a PDF (and PNGs)",
        description=(
            "Draws every nomogram of a results file written by `rocketgram nomograms` into "
            "one PDF: contents page(s) first (motor, class, total impulse, burn time, page), "
            "then one A4 landscape page per motor."
        ),
    )
    p.add_argument("results", help="results file (MCAP) of `rocketgram nomograms`")
    p.add_argument(
        "-o", "--out", required=True, metavar="PDF", help="the PDF to write (replaced atomically)"
    )
    p.add_argument(
        "--png", metavar="DIR", help="also write one PNG per motor page (150 dpi) into DIR"
    )
    p.add_argument(
        "--dpi", type=int, default=150, metavar="N", help="PNG resolution (default 150)"
    )
    p.add_argument(
        "--motor",
        action="append",
        default=[],
        metavar="NAME",
        help="only this motor (designation or common name; repeat for several)",
    )
    p.add_argument(
        "--manufacturer", metavar="NAME", help="only this manufacturer's motors (or: where to look)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run_render)


def run_render(args: argparse.Namespace) -> int:
    """Runs ``render``."""
    from rocketgram.render import render_pdf

    if args.dpi < 10 or args.dpi > 1200:
        raise SystemExit(f"rocketgram render: error: --dpi {args.dpi}: allowed 10 to 1200")
    results = open_results(args.results)
    records = select(results, args.motor, args.manufacturer)
    report = render_pdf(
        records, args.out, png_dir=args.png, progress=not args.no_progress, dpi=args.dpi
    )
    pngs = f", {len(report.pngs)} PNGs in {args.png}" if args.png else ""
    print(
        f"wrote {report.pdf} ({report.pages} pages: {report.contents_pages} contents, "
        f"{report.pages - report.contents_pages} motors{pngs}) in {report.seconds:.1f} s"
    )
    for f in results.failures:
        print(f"not in the file (failed in the run): {f.designation} ({f.manufacturer}): {f.error}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m rocketgram`` with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="python -m rocketgram",
        description="rocketgram: nomograms of apogee and time to apogee for rocket motors.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_render(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Parses ``argv`` (default ``sys.argv[1:]``), runs the subcommand, returns the exit
    status: 0 done, 1 a rocketgram or OS error (one line on stderr), 2 bad usage."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status: int = args.func(args)
    except (RocketgramError, OSError) as e:
        print(f"{parser.prog} {args.command}: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{parser.prog} {args.command}: interrupted", file=sys.stderr)
        return 130
    return status
