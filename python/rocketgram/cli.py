"""The ``python -m rocketgram`` command line: argparse subcommands.

- ``nomograms``: a catalogue folder to a PDF in one go: computes the nomograms of the selected
  motors in parallel (the same run as the Rust ``rocketgram nomograms``), keeps them in a
  results file (MCAP) beside the PDF, and renders them.
- ``render``: a results file of ``rocketgram nomograms`` to a PDF (contents page, one A4
  page per motor) and optionally PNGs.
- ``site``: a results file to a static web site (an index of the motors, one interactive
  chart each; :func:`rocketgram.site.write_site`).

Each subcommand is an ``add_<name>(subparsers)`` function that registers its parser and sets
``func`` to a ``run_<name>(args) -> int``; :func:`main` dispatches and turns rocketgram's
errors into one line on stderr and exit status 1.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from rocketgram._core import (
    Catalog,
    open_results,
    parse_length,
    write_nomograms,
)
from rocketgram.exceptions import InvalidValueError, RocketgramError

__all__ = [
    "add_nomograms",
    "add_render",
    "add_site",
    "build_parser",
    "main",
    "run_nomograms",
    "run_render",
    "run_site",
]


def _typed(parse: Callable[[str], float]) -> Callable[[str], float]:
    """An argparse ``type=`` from a unit-aware parser: its message becomes argparse's."""

    def convert(text: str) -> float:
        try:
            return parse(text)
        except InvalidValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None

    convert.__name__ = parse.__name__.removeprefix("parse_")
    return convert


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: give a whole number of at least 1")
    return value


def _add_page_options(p: argparse.ArgumentParser) -> None:
    """The options of every subcommand that draws pages."""
    p.add_argument("--png", metavar="DIR", help="also write one PNG per motor page into DIR")
    p.add_argument(
        "--dpi", type=int, default=150, metavar="N", help="PNG resolution (default 150)"
    )
    p.add_argument(
        "--jobs",
        type=_positive_int,
        default=os.cpu_count() or 1,
        metavar="N",
        help="processes drawing pages (default: every core)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars on stderr")


def add_nomograms(subparsers: Any) -> None:
    """Registers ``nomograms``."""
    p = subparsers.add_parser(
        "nomograms",
        help="compute the nomograms of catalogue motors and render them into a PDF",
        description=(
            "Computes the nomograms of the selected catalogue motors in parallel (the run of "
            "`rocketgram nomograms`), writes them to a results file (MCAP; default: the PDF's "
            "name with .mcap) and renders them into one PDF: contents page(s), then one A4 page "
            "per motor. Values take units: 1400m, 4600ft; 3000m for --apogee-line."
        ),
    )
    p.add_argument(
        "--catalog",
        metavar="DIR",
        help="catalogue folder (default: $ROCKETGRAM_CATALOG, else ./catalog)",
    )
    p.add_argument(
        "-o", "--out", required=True, metavar="PDF", help="the PDF to write (replaced atomically)"
    )
    p.add_argument(
        "--results", metavar="MCAP", help="results file to keep (default: <PDF name>.mcap)"
    )
    p.add_argument("--manufacturer", metavar="NAME", help="only this manufacturer's motors")
    p.add_argument(
        "--motor",
        action="append",
        default=[],
        metavar="NAME",
        help="only this motor (designation or common name; repeat for several)",
    )
    p.add_argument("--class", dest="impulse_class", metavar="CLASS", help="only this class")
    p.add_argument(
        "--site-altitude",
        type=_typed(parse_length),
        default=0.0,
        metavar="LENGTH",
        help="launch site altitude above sea level, e.g. 1400m, 4600ft (default 0)",
    )
    p.add_argument(
        "--temperature-offset",
        type=_float,
        default=0.0,
        metavar="KELVIN",
        help="the day's temperature minus the standard atmosphere's, K (default 0)",
    )
    p.add_argument(
        "--model",
        choices=("fm", "curve", "atmosphere"),
        default="atmosphere",
        help="flight model (default atmosphere)",
    )
    p.add_argument(
        "--apogee-line",
        type=_typed(parse_length),
        action="append",
        default=[],
        metavar="LENGTH",
        help="an apogee line on top of the round ones, e.g. a waiver ceiling (repeatable)",
    )
    p.add_argument(
        "--delay-tolerance",
        type=_float,
        default=1.0,
        metavar="S",
        help="half width of the delay bands, s (default 1)",
    )
    p.add_argument(
        "--grid", type=_positive_int, default=64, metavar="N", help="grid points per axis (64)"
    )
    p.add_argument(
        "--threads", type=_positive_int, metavar="N", help="worker threads (default: all cores)"
    )
    _add_page_options(p)
    p.set_defaults(func=run_nomograms)


def run_nomograms(args: argparse.Namespace) -> int:
    """Runs ``nomograms``: returns 0, or 1 when some motor failed (the others are rendered)."""
    from rocketgram.render import _Progress, render_pdf

    _check_dpi(args.dpi)
    pdf = Path(args.out)
    results_path = Path(args.results) if args.results else pdf.with_suffix(".mcap")
    if results_path.resolve() == pdf.resolve():
        raise SystemExit("rocketgram nomograms: error: --results must differ from --out")
    catalog = Catalog.open(args.catalog)
    bar: _Progress | None = None

    def progress(done: int, total: int, designation: str, error: str | None) -> None:
        nonlocal bar
        if bar is None:
            bar = _Progress(total, not args.no_progress, unit="motors", verb="computed")
        if error is not None:
            print(f"failed: {designation}: {error}", file=sys.stderr)
        bar.step(designation)

    report = write_nomograms(
        catalog,
        results_path,
        motors=args.motor,
        manufacturer=args.manufacturer,
        impulse_class=args.impulse_class,
        grid=args.grid,
        threads=args.threads,
        extra_apogee=args.apogee_line,
        delay_tolerance=args.delay_tolerance,
        site_altitude=args.site_altitude,
        model=args.model,
        temperature_offset=args.temperature_offset,
        progress=progress,
    )
    if bar is not None:
        bar.close()
    print(
        f"computed {report.done} of {report.total} motors ({len(report.failed)} failed) in "
        f"{report.elapsed_s:.1f} s on {report.threads} threads; wrote {report.path}"
    )
    results = open_results(results_path)
    if len(results) == 0:
        print("no nomogram to render: every motor failed", file=sys.stderr)
        return 1
    rendered = render_pdf(
        results, pdf, png_dir=args.png, progress=not args.no_progress, dpi=args.dpi,
        source=results_path, workers=args.jobs,
    )
    print(
        f"wrote {rendered.pdf} ({rendered.pages} pages) in {rendered.seconds:.1f} s"
        + (f", {len(rendered.pngs)} PNGs in {args.png}" if args.png else "")
    )
    for manufacturer, designation, error in report.failed:
        print(f"not in the PDF (failed): {designation} ({manufacturer}): {error}")
    return 1 if report.failed else 0


def _check_dpi(dpi: int) -> None:
    if dpi < 10 or dpi > 1200:
        raise SystemExit(f"rocketgram: error: --dpi {dpi}: allowed 10 to 1200")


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
        "--motor",
        action="append",
        default=[],
        metavar="NAME",
        help="only this motor (designation or common name; repeat for several)",
    )
    p.add_argument(
        "--manufacturer", metavar="NAME", help="only this manufacturer's motors (or: where to look)"
    )
    _add_page_options(p)
    p.set_defaults(func=run_render)


def run_render(args: argparse.Namespace) -> int:
    """Runs ``render``."""
    from rocketgram.render import render_pdf

    _check_dpi(args.dpi)
    results = open_results(args.results)
    records = results.select(args.motor, manufacturer=args.manufacturer)
    report = render_pdf(
        records, args.out, png_dir=args.png, progress=not args.no_progress, dpi=args.dpi,
        source=args.results, workers=args.jobs,
    )
    pngs = f", {len(report.pngs)} PNGs in {args.png}" if args.png else ""
    print(
        f"wrote {report.pdf} ({report.pages} pages: {report.contents_pages} contents, "
        f"{report.pages - report.contents_pages} motors{pngs}) in {report.seconds:.1f} s"
    )
    for f in results.failures:
        print(f"not in the file (failed in the run): {f.designation} ({f.manufacturer}): {f.error}")
    return 0


def add_site(subparsers: Any) -> None:
    """Registers ``site``."""
    p = subparsers.add_parser(
        "site",
        help="write the nomograms of a results file as a static web site",
        description=(
            "Writes one folder of static files from a results file of `rocketgram nomograms`: "
            "index.html (the motor table: sortable, searchable, with a guide column for your "
            "rocket) and one interactive chart per motor. Opens from disk or any web server, "
            "offline. The folder is written to a temporary folder and renamed; an existing "
            "site there is replaced, any other non-empty folder is refused."
        ),
    )
    p.add_argument("results", help="results file (MCAP) of `rocketgram nomograms`")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="the site folder to write")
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
    p.add_argument("--title", metavar="TEXT", help="heading of the index page")
    p.set_defaults(func=run_site)


def run_site(args: argparse.Namespace) -> int:
    """Runs ``site``."""
    from rocketgram.site import write_site

    results = open_results(args.results)
    records = results.select(args.motor or (), manufacturer=args.manufacturer)
    report = write_site(records, args.out, title=args.title)
    print(
        f"wrote {report.path}: {report.motors} motor charts, {report.files} files, "
        f"{report.bytes / 1e6:.1f} MB in {report.seconds:.1f} s; open "
        f"{report.path / 'index.html'}"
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
    add_nomograms(sub)
    add_render(sub)
    add_site(sub)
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
