"""The ``rocketgram`` command of the Python package (also ``python -m rocketgram``).

It is the Rust command line itself (``crates/rocketgram-cli``, run through the bindings by
``_core.cli_main``): every subcommand and every option is declared once, in clap, so help,
defaults, units, errors and exit codes (0 done, 1 failure, 2 bad usage) are those of the
``rocketgram`` binary that ``cargo`` builds. The commands that draw (``render``, ``site``, and
``nomograms -o FILE.pdf`` after computing the results file) are the Python functions
registered here with :func:`command`; the binary without Python refuses them and says to
install this package.

A drawing command gets the arguments clap parsed, as an ``argparse.Namespace`` with the
clap argument ids as attributes (snake_case: ``results``, ``out``, ``motors``, ``png``,
``dpi``, ``jobs``, ``no_progress``, ``rocket``, ``units``...; paths as ``str``, values in SI
units), and the global ``--catalog`` as ``catalog`` (None when not given), and returns its
exit status. Adding one, as ``site`` was added:

1. in ``crates/rocketgram-cli/src/commands/draw.rs``, a ``SiteArgs`` struct
   (``#[derive(Args, Serialize)]``, its options with their help) and a ``Site(SiteArgs)``
   variant of ``Command`` dispatched with ``draw(host, "site", &args)``;
2. here::

       @command("site")
       def run_site(args: argparse.Namespace) -> int:
           ...

Ctrl-C and SIGTERM: while Rust computes nomograms or the guide, the command stops after the
work under way (the Rust side calls :func:`_catch` around it and polls the handlers), removes
its temporary files and exits with status 130 (SIGINT) or 143 (SIGTERM), as the binary does;
elsewhere in Rust (catalogue loading, a flight) Ctrl-C ends the process at once, as in the
binary. While Python draws, SIGINT raises ``KeyboardInterrupt`` and SIGTERM
:class:`Terminated`, which remove the temporary files of the pages being written; the command
exits with 130 or 143.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from rocketgram import _core
from rocketgram.exceptions import RocketgramError

__all__ = ["COMMANDS", "Terminated", "command", "main", "run_render", "run_site"]

DrawCommand = Callable[[argparse.Namespace], int]

#: The drawing commands by name: what ``_core.cli_main`` calls back for them.
COMMANDS: dict[str, DrawCommand] = {}


def command(name: str) -> Callable[[DrawCommand], DrawCommand]:
    """Registers a drawing command under its clap subcommand's name."""

    def register(run: DrawCommand) -> DrawCommand:
        COMMANDS[name] = run
        return run

    return register


@command("render")
def run_render(args: argparse.Namespace) -> int:
    """``render``, and the drawing half of ``nomograms -o FILE.pdf``: the records of a results
    file (all, or ``--motor``/``--manufacturer``) into one PDF and optionally PNGs."""
    from rocketgram.render import render_pdf

    rocket = catalog = None
    if getattr(args, "rocket", None) is not None:
        # The rocket file first: its mistakes are the user's to fix before any drawing.
        rocket = _core.Rocket.from_toml(args.rocket)
        catalog = _core.Catalog.open(getattr(args, "catalog", None))
    results = _core.open_results(args.results)
    records = results.select(args.motors, manufacturer=args.manufacturer)
    if not records:
        print(f"error: {args.results}: no nomogram to render (every motor failed)", file=sys.stderr)
        return 1
    report = render_pdf(
        records,
        args.out,
        png_dir=args.png,
        progress=not args.no_progress,
        dpi=args.dpi,
        source=args.results,
        workers=args.jobs or os.cpu_count() or 1,
        rocket=rocket,
        units=getattr(args, "units", "metric"),
        catalog=catalog,
    )
    pngs = f", {len(report.pngs)} PNGs in {args.png}" if args.png else ""
    guide = f"{report.guide_pages} guide, " if report.guide_pages else ""
    motors = report.pages - report.contents_pages - report.guide_pages
    print(
        f"wrote {report.pdf} ({report.pages} pages: {guide}{report.contents_pages} contents, "
        f"{motors} motors{pngs}) in {report.seconds:.1f} s"
    )
    if rocket is not None:
        print(
            f"{len(report.fitting)} of {motors} motors fit the rocket"
            + (f": {', '.join(report.fitting)}" if report.fitting else "")
        )
    for f in results.failures:
        print(f"not in the file (failed in the run): {f.designation} ({f.manufacturer}): {f.error}")
    return 0


@command("site")
def run_site(args: argparse.Namespace) -> int:
    """``site``: the records of a results file (all, or ``--motor``/``--manufacturer``) into
    a static web site (:func:`rocketgram.site.write_site`)."""
    from rocketgram.site import write_site

    results = _core.open_results(args.results)
    records = results.select(args.motors, manufacturer=args.manufacturer)
    report = write_site(records, args.out, title=args.title)
    print(
        f"wrote {report.path}: {report.motors} motor charts, {report.files} files, "
        f"{report.bytes / 1e6:.1f} MB in {report.seconds:.1f} s; open "
        f"{report.path / 'index.html'}"
    )
    for f in results.failures:
        print(f"not in the file (failed in the run): {f.designation} ({f.manufacturer}): {f.error}")
    return 0


class Terminated(BaseException):
    """Raised by the command line's SIGTERM handler: like ``KeyboardInterrupt``, it unwinds
    (removing temporary files) and the command exits with status 143."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(f"signal {signum}")


@contextmanager
def _handlers(sigint: Any, sigterm: Any) -> Iterator[None]:
    """``sigint`` and ``sigterm`` as the handlers meanwhile (only the main thread may set
    handlers; elsewhere nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = (signal.signal(signal.SIGINT, sigint), signal.signal(signal.SIGTERM, sigterm))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous[0])
        signal.signal(signal.SIGTERM, previous[1])


_CAUGHT: list[tuple[Any, Any]] = []


def _catch(on: bool) -> None:
    """What ``_core.cli_main`` calls around the work that stops cleanly: Python's handlers
    for SIGINT and SIGTERM (polled by the Rust side) while ``on``, the previous ones after."""
    if threading.current_thread() is not threading.main_thread():
        return
    if on:
        _CAUGHT.append(
            (
                signal.signal(signal.SIGINT, signal.default_int_handler),
                signal.signal(signal.SIGTERM, _raise_terminated),
            )
        )
    elif _CAUGHT:
        sigint, sigterm = _CAUGHT.pop()
        signal.signal(signal.SIGINT, sigint)
        signal.signal(signal.SIGTERM, sigterm)


def _draw(name: str, args: dict[str, Any]) -> int:
    """What ``_core.cli_main`` calls for a drawing command: runs it with Python's Ctrl-C
    handling, prints rocketgram's and the OS's errors as one line (as the Rust side does)."""
    try:
        with _handlers(signal.default_int_handler, _raise_terminated):
            return COMMANDS[name](argparse.Namespace(**args))
    except (RocketgramError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        sys.stdout.flush()
        sys.stderr.flush()


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line on ``argv`` (default ``sys.argv[1:]``) and returns the exit
    status: 0 done, 1 failure (one line on stderr), 2 bad usage, 130 interrupted (SIGINT),
    143 terminated (SIGTERM)."""
    args = list(sys.argv[1:] if argv is None else argv)
    sys.stdout.flush()
    try:
        with _handlers(signal.SIG_DFL, signal.SIG_DFL):
            return _core.cli_main(["rocketgram", *args], _draw, _catch)
    except KeyboardInterrupt:
        print("rocketgram: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("rocketgram: terminated", file=sys.stderr)
        return 143
