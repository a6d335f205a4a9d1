"""Many nomograms into one PDF (and PNGs): a contents page, then one A4 page per motor.

:func:`render_pdf` is what ``python -m rocketgram render`` runs; it takes the records of
:func:`rocketgram.open_results` or nomograms from :func:`rocketgram.nomogram` alike. It needs
matplotlib (the ``plot`` extra) but not pyplot: the pages are drawn on one reused
``Figure`` per process.

How a catalogue PDF is written (with pypdf; without it, every page is drawn whole with
matplotlib's ``PdfPages``):

- A nomogram page is three layers (:func:`rocketgram.plot._layer`): the frame (background,
  drag panels, ``K`` axis), the legend, and the page's own content. Frames and legends
  repeat from motor to motor (the AeroTech folder has 9 and 10 distinct ones,
  :func:`rocketgram.plot._stamp_keys`), so each is drawn once, with the first page that
  shows it, and put under every page that shows it as a form XObject ("stamp").
- Each process writes one PDF file; ``source`` and ``workers`` add helper processes that
  read the results file themselves and take the next page from a shared counter, as this
  process does. pypdf then joins the contents and the motor pages in order, each with its
  stamps.
- The PDF renderer (:func:`_text_renderer`) lays each distinct text out once per file and
  remembers text metrics: on a catalogue page most texts (tick labels, level labels,
  units) recur.

The result shows what matplotlib's own PDF output shows, page for page
(``tests/python/test_render.py``); the timings are in ``benches/README.md``
(``benches/render.py``).
"""

from __future__ import annotations

import datetime
import functools
import math
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Iterable, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from rocketgram._core import InvalidValueError, Nomogram, NomogramRecord, open_results
from rocketgram.units import Units
from rocketgram.units import units as units_of

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from rocketgram._core import Catalog, GuideEntry, Rocket
    from rocketgram.plot import RocketPoint

__all__ = ["RenderReport", "png_name", "render_pdf"]

#: A4 landscape, inches.
A4_LANDSCAPE = (11.69, 8.27)
#: Rows of the contents table per page.
CONTENTS_ROWS = 38


def _pdf_settings() -> AbstractContextManager[None]:
    """Light compression and TrueType fonts: measured 25-30 % less time per page than
    matplotlib's defaults (level 6, Type 3 fonts), for a file about 9 % larger."""
    import matplotlib

    return matplotlib.rc_context({"pdf.compression": 1, "pdf.fonttype": 42})


@dataclass(frozen=True)
class RenderReport:
    """What :func:`render_pdf` wrote."""

    #: The PDF.
    pdf: Path
    #: Pages in it: guide pages, contents pages, one per motor.
    pages: int
    #: Contents pages at the front.
    contents_pages: int
    #: The PNGs, one per motor page, in page order (empty without ``png_dir``).
    pngs: tuple[Path, ...]
    #: Wall time, s.
    seconds: float
    #: Guide pages at the front (with a rocket), before the contents.
    guide_pages: int = 0
    #: The motors the guide page lists (those that fit the rocket), ``"manufacturer
    #: designation"``, in the page's order.
    fitting: tuple[str, ...] = ()


class _Progress:
    """A progress bar on stderr without dependencies: redrawn in place on a terminal, a line
    every tenth of the way otherwise (logs stay short)."""

    def __init__(
        self,
        total: int,
        enabled: bool,
        stream: TextIO | None = None,
        *,
        unit: str = "pages",
        verb: str = "rendered",
    ) -> None:
        self.total = max(total, 1)
        self.unit = unit
        self.verb = verb
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = enabled and self.stream.isatty()
        self.start = time.monotonic()
        self.done = 0
        self.next_line = 0.1

    def step(self, what: str) -> None:
        self.done += 1
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.start
        rate = self.done / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else 0.0
        frac = self.done / self.total
        if self.tty:
            width = 30
            filled = round(width * frac)
            bar = "#" * filled + "." * (width - filled)
            self.stream.write(
                f"\r[{bar}] {self.done}/{self.total} {self.unit}  {rate:4.1f}/s  "
                f"{left:4.0f} s left  {what[:24]:<24}"
            )
            self.stream.flush()
        elif frac + 1e-9 >= self.next_line or self.done == self.total:
            self.stream.write(
                f"{self.verb} {self.done}/{self.total} {self.unit} ({elapsed:.0f} s, {rate:.1f}/s)\n"
            )
            self.next_line = math.floor(frac * 10 + 1e-9) / 10 + 0.1
            self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _nomogram_of(item: NomogramRecord | Nomogram) -> Nomogram:
    if isinstance(item, NomogramRecord):
        return item.nomogram
    if isinstance(item, Nomogram):
        return item
    raise TypeError(
        f"render_pdf takes NomogramRecord or Nomogram objects, not {type(item).__name__}"
    )


def png_name(page: int, nomo: Nomogram) -> str:
    """File name of a motor page's PNG: page number, manufacturer and designation, with
    anything but letters, digits, ``.`` and ``-`` replaced (``"005-AeroTech-J350W.png"``)."""
    m = nomo.motor
    safe = re.sub(r"[^A-Za-z0-9.\-]+", "_", f"{m.manufacturer}-{m.designation}").strip("_")
    return f"{page:03d}-{safe}.png"


def _contents_page(
    fig: Figure, rows: Sequence[tuple[str, ...]], page: int, pages: int, title: str
) -> None:
    """One page of the contents table, drawn as text (crisp and searchable in the PDF)."""
    fig.clear()
    fig.text(0.06, 0.93, title, fontsize=15, weight="bold")
    fig.text(0.94, 0.93, f"contents {page}/{pages}", fontsize=9, ha="right", color="#555555")
    columns = [
        (0.06, "left", "page"),
        (0.12, "left", "manufacturer"),
        (0.27, "left", "motor"),
        (0.39, "left", "class"),
        (0.58, "right", "total impulse (N·s)"),
        (0.70, "right", "burn time (s)"),
        (0.82, "right", "avg. thrust (N)"),
        (0.86, "left", "delays (s)"),
    ]
    top, step = 0.875, 0.0205
    for x, ha, head in columns:
        fig.text(x, top, head, fontsize=8.5, weight="bold", ha=ha)
    fig.add_artist(_hline(fig, top - 0.007))
    fig.text(0.06, 0.045, "delays: P = plugged (no ejection charge)", fontsize=7.5, color="#555555")
    for i, row in enumerate(rows):
        y = top - (i + 1) * step - 0.004
        if i % 2 == 1:
            fig.add_artist(_band(fig, y, step))
        for (x, ha, _), cell in zip(columns, row):
            fig.text(x, y, cell, fontsize=8, ha=ha, va="center")


def _hline(fig: Figure, y: float):  # type: ignore[no-untyped-def]
    from matplotlib.lines import Line2D

    return Line2D([0.06, 0.94], [y, y], transform=fig.transFigure, color="black", lw=0.6)


def _band(fig: Figure, y: float, h: float):  # type: ignore[no-untyped-def]
    from matplotlib.patches import Rectangle

    return Rectangle(
        (0.055, y - h / 2),
        0.89,
        h,
        transform=fig.transFigure,
        fc="#eef1f5",
        ec="none",
        zorder=-1,
    )


def _contents_row(page: int, nomo: Nomogram) -> tuple[str, ...]:
    m = nomo.motor
    delays = m.delays_list
    return (
        str(page),
        m.manufacturer,
        m.designation,
        m.impulse_class,
        f"{m.total_impulse_ns:.1f}",
        f"{m.burn_time_s:.2f}",
        f"{m.average_thrust_n:.1f}",
        delays or "-",
    )


def creation_date() -> datetime.datetime:
    """The creation date written into PDFs: ``$SOURCE_DATE_EPOCH`` (seconds since 1970, UTC)
    when set, as reproducible builds do, so the same records give the same bytes; else now.

    Raises
    ------
    InvalidValueError
        ``$SOURCE_DATE_EPOCH`` is not a whole number of seconds >= 0.
    """
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is None:
        return datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    try:
        seconds = int(epoch)
        if seconds < 0:
            raise ValueError(epoch)
        return datetime.datetime.fromtimestamp(seconds, datetime.timezone.utc)
    except (ValueError, OverflowError, OSError):
        raise InvalidValueError(
            f"SOURCE_DATE_EPOCH = {epoch[:40]!r}: must be a whole number of seconds >= 0"
        ) from None


def _pdf_date(when: datetime.datetime) -> str:
    """A PDF date string (ISO 32000 §7.9.4), UTC."""
    return when.astimezone(datetime.timezone.utc).strftime("D:%Y%m%d%H%M%SZ")


def render_pdf(
    records: Iterable[NomogramRecord | Nomogram],
    path: str | os.PathLike[str],
    png_dir: str | os.PathLike[str] | None = None,
    progress: bool = True,
    *,
    dpi: int = 150,
    title: str | None = None,
    source: str | os.PathLike[str] | None = None,
    workers: int = 1,
    rocket: Rocket | None = None,
    units: str = "metric",
    catalog: Catalog | None = None,
) -> RenderReport:
    """Writes the nomograms into one PDF: contents page(s), then one A4 page per motor.

    The PDF is written to a temporary file beside ``path`` and renamed onto it at the end,
    so an interrupted run leaves any earlier file intact.

    Parameters
    ----------
    records : iterable of NomogramRecord or Nomogram
        From :func:`rocketgram.open_results` (a ``Results`` is iterable) or
        :func:`rocketgram.nomogram`; pages follow this order.
    path : str or os.PathLike
        The PDF.
    png_dir : str or os.PathLike, optional
        Also write one PNG per motor page there (created if missing), named by
        :func:`png_name`.
    progress : bool, default True
        Show progress on stderr.
    dpi : int, default 150
        Resolution of the PNGs.
    title : str, optional
        Heading of the contents page; default names the manufacturers.
    source : str or os.PathLike, optional
        The results file ``records`` were read from. With it and ``workers > 1``, up to
        ``workers - 1`` more processes, each reading the file itself, draw motor pages
        beside this one (for at least :data:`MIN_PAGES_PER_PROCESS` pages each).
    workers : int, default 1
        Processes drawing motor pages, this one included (see ``source``).
    rocket : Rocket, optional
        Marks the rocket on every motor page (:func:`rocketgram.plot.rocket_point`). With
        ``catalog``, the guide (:func:`rocketgram.guide`, at each chart's site and model)
        decides which motors fit, their sold/drilled delays and status, and a guide page in
        front lists the motors of ``records`` that fit.
    units : {"metric", "imperial"}, default "metric"
        Units of the pages (see :func:`rocketgram.plot.nomogram`).
    catalog : Catalog, optional
        The catalogue the records' motors are looked up in for the guide (with ``rocket``).

    Returns
    -------
    RenderReport

    Raises
    ------
    ValueError
        No records.
    TypeError
        An item is neither a ``NomogramRecord`` nor a ``Nomogram``.
    OSError
        The PDF or a PNG cannot be written.
    RuntimeError
        A drawing process failed or died.
    """
    started = time.monotonic()
    items = list(records)
    nomos = [_nomogram_of(r) for r in items]
    if not nomos:
        raise ValueError("render_pdf: no records to render")
    helpers = 0
    if _have_pypdf() and source is not None and all(isinstance(r, NomogramRecord) for r in items):
        helpers = max(0, min(workers, len(nomos) // MIN_PAGES_PER_PROCESS) - 1)
    if helpers:
        # The helpers' fork server imports matplotlib while this process imports it and
        # plans the pages, instead of after (starting a helper waits for those imports).
        _mp_context(start=True)

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    from rocketgram import plot

    u = units_of(units)
    points: list[RocketPoint | None] = [None] * len(nomos)
    guide_rows: list[tuple[str, ...]] = []
    fitting: list[str] = []
    if rocket is not None:
        points, guide_rows, fitting = _rocket_pages(items, nomos, rocket, catalog, u)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    png_path = Path(png_dir) if png_dir is not None else None
    if png_path is not None:
        png_path.mkdir(parents=True, exist_ok=True)

    n_guide = math.ceil(len(guide_rows) / GUIDE_ROWS) if rocket is not None else 0
    n_guide = max(n_guide, 1) if rocket is not None else 0
    n_contents = math.ceil(len(nomos) / CONTENTS_ROWS)
    first_page = n_guide + n_contents + 1
    guide_rows = [(str(first_page + int(r[0])), *r[1:]) for r in guide_rows]
    rows = [_contents_row(first_page + i, n) for i, n in enumerate(nomos)]
    if title is None:
        makers = sorted({n.motor.manufacturer for n in nomos})
        title = f"rocketgram nomograms: {', '.join(makers[:4])}" + (
            f" and {len(makers) - 4} more" if len(makers) > 4 else ""
        )

    fig = Figure(figsize=A4_LANDSCAPE)
    FigureCanvasAgg(fig)
    creation_date()  # a bad $SOURCE_DATE_EPOCH is refused before any work
    bar = _Progress(len(nomos), progress)
    fd, temp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    pngs: list[Path] = []

    def contents(pdf: Any) -> None:
        """Draws the guide and contents pages into ``pdf`` (a ``PdfPages`` or a
        :class:`_Pdf`)."""

        def save() -> None:
            if isinstance(pdf, _Pdf):
                pdf.page(fig)
            else:
                pdf.savefig(fig)

        for g in range(n_guide):
            chunk = guide_rows[g * GUIDE_ROWS : (g + 1) * GUIDE_ROWS]
            assert rocket is not None
            _guide_page(fig, chunk, g + 1, n_guide, rocket, u, catalog is not None, len(nomos))
            save()
        for c in range(n_contents):
            chunk = rows[c * CONTENTS_ROWS : (c + 1) * CONTENTS_ROWS]
            _contents_page(fig, chunk, c + 1, n_contents, title)
            save()

    try:
        with _pdf_settings():
            if _have_pypdf():
                indices = [
                    r.index if isinstance(r, NomogramRecord) else i for i, r in enumerate(items)
                ]
                jobs = _plan(nomos, indices, first_page, png_path, points, u.name)
                pngs = _stamped_pdf(
                    nomos,
                    jobs,
                    contents,
                    fig,
                    Path(temp_name),
                    title,
                    png_path,
                    dpi,
                    bar,
                    Path(source) if source is not None and helpers else None,
                    helpers,
                )
            else:
                with PdfPages(
                    temp_name,
                    metadata={
                        "Title": title,
                        "Creator": "rocketgram",
                        "CreationDate": creation_date(),
                    },
                ) as pdf:
                    contents(pdf)
                    for i, nomo in enumerate(nomos):
                        plot.nomogram(nomo, fig=fig, rocket=points[i], units=u.name)
                        pdf.savefig(fig)
                        if png_path is not None:
                            out = png_path / png_name(first_page + i, nomo)
                            fig.savefig(out, dpi=dpi, format="png")
                            pngs.append(out)
                        bar.step(nomo.motor.designation)
        os.chmod(temp_name, 0o644)
        os.replace(temp_name, target)
    except BaseException:
        try:
            os.unlink(temp_name)
        except FileNotFoundError:
            pass
        raise
    finally:
        bar.close()
    return RenderReport(
        pdf=target,
        pages=n_guide + n_contents + len(nomos),
        contents_pages=n_contents,
        pngs=tuple(pngs),
        seconds=time.monotonic() - started,
        guide_pages=n_guide,
        fitting=tuple(fitting),
    )


#: Rows of the guide table per page.
GUIDE_ROWS = 34


def _rocket_pages(
    items: Sequence[NomogramRecord | Nomogram],
    nomos: Sequence[Nomogram],
    rocket: Rocket,
    catalog: Catalog | None,
    u: Units,
) -> tuple[list[RocketPoint | None], list[tuple[str, ...]], list[str]]:
    """The rocket's point on every motor page, the guide page's rows and the fitting motors.

    With a catalogue, the guide runs once per distinct site, temperature offset and model of
    the charts, over every catalogue motor that fits the rocket (the guide's own fit rule);
    the records' motors found among its entries fit, in the guide's order (lowest apogee
    first). A record without an entry gets its point from a plain flight, marked as not
    fitting. Without a catalogue every point is a plain flight and the guide page says so.
    """
    import dataclasses

    from rocketgram import plot
    from rocketgram._core import guide
    from rocketgram.exceptions import MotorLookupError

    entries: dict[tuple[Any, ...], dict[tuple[str, str], GuideEntry]] = {}
    order: dict[tuple[Any, ...], list[GuideEntry]] = {}
    if catalog is not None:
        for nomo in nomos:
            key = (nomo.site_altitude_m, nomo.temperature_offset_k, nomo.model)
            if key in entries:
                continue
            try:
                result = guide(
                    catalog,
                    rocket,
                    site_altitude=nomo.site_altitude_m,
                    temperature_offset=nomo.temperature_offset_k,
                    model=nomo.model,
                )
            except MotorLookupError:  # no catalogue motor fits the rocket at all
                result = None
            found = result.entries if result is not None else []
            order[key] = found
            entries[key] = {(e.manufacturer, e.designation): e for e in found}
    points: list[RocketPoint | None] = []
    fit_pages: dict[tuple[str, str], int] = {}
    for i, (item, nomo) in enumerate(zip(items, nomos)):
        key = (nomo.site_altitude_m, nomo.temperature_offset_k, nomo.model)
        m = nomo.motor
        entry = entries.get(key, {}).get((m.manufacturer, m.designation))
        settings = item.nomogram_kwargs() if isinstance(item, NomogramRecord) else None
        point = plot.rocket_point(nomo, rocket, entry=entry, settings=settings)
        if catalog is not None and entry is None:
            point = dataclasses.replace(point, status="does not fit the rocket's motor mount")
        points.append(point)
        if entry is not None:
            fit_pages.setdefault((m.manufacturer, m.designation), i)
    rows: list[tuple[str, ...]] = []
    fitting: list[str] = []
    seen: set[tuple[str, str]] = set()
    for found in order.values():
        for e in found:
            ident = (e.manufacturer, e.designation)
            if ident not in fit_pages or ident in seen:
                continue
            seen.add(ident)
            fitting.append(f"{e.manufacturer} {e.designation}")
            rows.append(_guide_row(fit_pages[ident], e, u))
    return points, rows, fitting


def _guide_row(index: int, e: GuideEntry, u: Units) -> tuple[str, ...]:
    """One motor of the guide page; ``index`` is its place among the motor pages (the page
    number is filled in when the pages are counted)."""
    from rocketgram import plot

    nearest = "-"
    if e.nearest_delay is not None:
        d, _, kind = e.nearest_delay
        nearest = f"{d:g}" + (f" {kind}" if kind != "listed" else "")
    elif e.plugged:
        nearest = "plugged"

    def num(v: float | None, fmt: str) -> str:
        return "-" if v is None else format(v, fmt)

    return (
        str(index),
        e.manufacturer,
        e.designation,
        "-" if e.apogee_m is None else f"{u.h(e.apogee_m):.0f}",
        num(e.apex_time_s, ".1f"),
        num(e.ideal_delay_s, ".1f"),
        nearest,
        f"{e.liftoff_mass_kg * u.mass[0]:.2f}",
        num(e.thrust_to_weight, ".1f"),
        "-" if e.rail_exit_velocity_m_s is None else f"{u.h(e.rail_exit_velocity_m_s):.0f}",
        plot.status_text(e.status),
    )


def _guide_page(
    fig: Figure,
    rows: Sequence[tuple[str, ...]],
    page: int,
    pages: int,
    rocket: Rocket,
    u: Units,
    guided: bool,
    motors: int,
) -> None:
    """One page of the guide table: the rocket, then the motors of the file that fit it."""
    from rocketgram import plot

    fig.clear()
    name = rocket.name or "the rocket"
    fig.text(0.06, 0.93, f"Motor guide: {name}", fontsize=15, weight="bold")
    fig.text(0.94, 0.93, f"guide {page}/{pages}", fontsize=9, ha="right", color="#555555")
    cd = f"Cd {rocket.cd:.3g}" + (
        f" ± {rocket.cd_uncertainty:.2g}" if rocket.cd_uncertainty else ""
    )
    if rocket.drag_table is not None:
        cd = "Cd(Mach) table, low-Mach " + cd
    dry = f"dry mass {u.mass_text(rocket.dry_mass_kg)}"
    if rocket.dry_mass_uncertainty_kg:
        dry += f" ± {u.small_mass_text(rocket.dry_mass_uncertainty_kg)}"
    limit = rocket.max_motor_length_m
    fig.text(
        0.06,
        0.905,
        f"{dry},  body diameter {u.diameter_text(rocket.diameter_m)},  {cd},  motor mount "
        f"{u.diameter_text(rocket.mount_diameter_m)}"
        + (f" (motors up to {u.diameter_text(limit)} long)" if limit else "")
        + f",  rail {u.h(rocket.rail_length_m):.1f} {u.height[1]}",
        fontsize=9,
    )
    if not guided:
        fig.text(
            0.06,
            0.85,
            "No catalogue given: which motors fit, and their status, are not "
            "known; each motor page shows the rocket's flight.",
            fontsize=10,
        )
        return
    fig.text(
        0.06,
        0.885,
        f"{len(rows) if pages == 1 else 'these'} of the {motors} motors in this file fit "
        "(the guide's order: lowest apogee first); each motor's page marks the rocket.",
        fontsize=8.5,
        color="#555555",
    )
    if not rows:
        fig.text(0.06, 0.83, "No motor of this file fits the rocket's motor mount.", fontsize=10)
        return
    h, speed = u.height[1], "ft/s" if u.imperial else "m/s"
    columns = [
        (0.06, "left", "page"),
        (0.095, "left", "manufacturer"),
        (0.20, "left", "motor"),
        (0.34, "right", f"apogee ({h})"),
        (0.41, "right", "to apogee"),
        (0.49, "right", "ideal delay"),
        (0.51, "left", "nearest delay"),
        (0.665, "right", f"liftoff ({u.mass[1]})"),
        (0.71, "right", "T/W"),
        (0.80, "right", f"off rail ({speed})"),
        (0.815, "left", "status"),
    ]
    top, step = 0.845, 0.0205
    for x, ha, head in columns:
        fig.text(x, top, head, fontsize=8, weight="bold", ha=ha)
    fig.add_artist(_hline(fig, top - 0.007))
    fig.text(
        0.06,
        0.045,
        "times in s: to apogee from ignition; ideal delay = apogee time − burnout time; nearest "
        "of the motor's delays (sold or drilled where the guide knows); liftoff mass with the "
        "motor; T/W at liftoff",
        fontsize=7.5,
        color="#555555",
    )
    for i, row in enumerate(rows):
        y = top - (i + 1) * step - 0.004
        if i % 2 == 1:
            fig.add_artist(_band(fig, y, step))
        for (x, ha, _), cell in zip(columns[:-1], row[:-1]):
            fig.text(x, y, cell, fontsize=8, ha=ha, va="center")
        # The status to the page's right margin: a long one in a smaller font.
        room = (0.985 - columns[-1][0]) * A4_LANDSCAPE[0] * 72.0
        wide, _ = plot._text_size_pt(row[-1], 7.0)
        size = 7.0 if wide <= room else max(7.0 * room / wide, 4.5)
        fig.text(columns[-1][0], y, row[-1], fontsize=size, ha="left", va="center")


def _have_pypdf() -> bool:
    try:
        import pypdf  # noqa: F401
    except ImportError:
        return False
    return True


#: Fewest motor pages per drawing process: a helper process spends about as long starting
#: (imports, reading the results file) as drawing this many pages.
MIN_PAGES_PER_PROCESS = 24


@dataclass(frozen=True)
class _Job:
    """One motor page to draw: its place among the motor pages, the record (index into the
    results file, or into the nomograms given), the stamps it needs (ids, in stacking
    order) and those first needed here, to draw too (``(id, layer)``), its PNG name."""

    position: int
    index: int
    stamps: tuple[int, ...]
    new_stamps: tuple[tuple[int, str], ...]
    png: str | None
    #: The rocket on this page, if any, and the units of the page.
    point: RocketPoint | None = None
    units: str = "metric"


def _plan(
    nomos: Sequence[Nomogram],
    indices: Sequence[int],
    first_page: int,
    png_dir: Path | None,
    points: Sequence[RocketPoint | None] | None = None,
    unit_system: str = "metric",
) -> list[_Job]:
    """The motor pages as jobs: each distinct fixed layer (:func:`rocketgram.plot._layer`,
    keyed by :func:`rocketgram.plot._stamp_keys`) gets one stamp, drawn with the first
    page that needs it and stamped under every page that shows it."""
    from rocketgram import plot

    ids: dict[tuple[str, Any], int] = {}
    jobs = []
    for pos, (nomo, index) in enumerate(zip(nomos, indices)):
        point = points[pos] if points is not None else None
        keys = plot._stamp_keys(nomo, point, unit_system)
        stamps = []
        new = []
        for layer in plot.LAYERS:
            if layer not in keys:
                continue
            sid = ids.get((layer, keys[layer]))
            if sid is None:
                sid = ids[(layer, keys[layer])] = len(ids)
                new.append((sid, layer))
            stamps.append(sid)
        png = png_name(first_page + pos, nomo) if png_dir is not None else None
        jobs.append(_Job(pos, index, tuple(stamps), tuple(new), png, point, unit_system))
    return jobs


class _Part:
    """Draws motor pages into one PDF file: per job the stamps first needed there (one page
    each, with only that layer shown), then the page's own layer; records where each is."""

    def __init__(self, path: Path, png_dir: Path | None, dpi: int, fig: Figure | None = None):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.path = path
        self.png_dir = png_dir
        self.dpi = dpi
        if fig is None:
            fig = Figure(figsize=A4_LANDSCAPE)
            FigureCanvasAgg(fig)
        self.fig = fig
        self.pdf = _Pdf(path)
        self.count = 0
        #: Motor page position -> page index in this file; stamp id -> page index.
        self.pages: dict[int, int] = {}
        self.stamps: dict[int, int] = {}

    def _save(self) -> int:
        self.pdf.page(self.fig)
        self.count += 1
        return self.count - 1

    def draw(self, job: _Job, nomo: Nomogram) -> dict[str, Any]:
        """Draws one job; returns what the joining step needs to know of it."""
        from rocketgram import plot

        layers = {layer for _, layer in job.new_stamps}
        full = self.png_dir is not None
        plot._draw(
            nomo,
            self.fig,
            frame=full or "frame" in layers,
            legend=full or "legend" in layers,
            point=job.point,
            unit_system=job.units,
        )
        made = {}
        for sid, layer in job.new_stamps:
            with plot._layer(self.fig, layer):
                made[sid] = self._save()
        with plot._layer(self.fig, "page"):
            page = self._save()
        self.pages[job.position] = page
        self.stamps.update(made)
        png = None
        if self.png_dir is not None and job.png is not None:
            png = str(self.png_dir / job.png)
            self.fig.savefig(png, dpi=self.dpi, format="png")
        return {
            "position": job.position,
            "page": page,
            "stamps": made,
            "png": png,
            "designation": nomo.motor.designation,
        }

    def close(self) -> None:
        self.pdf.close()


def _stamped_pdf(
    nomos: Sequence[Nomogram],
    jobs: list[_Job],
    contents: Any,
    fig: Figure,
    out: Path,
    title: str,
    png_dir: Path | None,
    dpi: int,
    bar: _Progress,
    source: Path | None,
    helpers: int,
) -> list[Path]:
    """Draws the motor pages here and in ``helpers`` more processes (reading ``source``),
    each process into its own PDF file, taking the next job from a shared counter; then
    joins the contents and the pages, in order, stamping each page's fixed layers under it
    as form XObjects (:func:`_join`)."""
    import multiprocessing

    parts_dir = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    procs: list[Any] = []
    parts: dict[int, _Part] = {}
    try:
        ctx = _mp_context() if helpers else multiprocessing.get_context()
        counter = ctx.Value("i", 0)
        messages = ctx.Queue() if helpers else None
        for h in range(helpers):
            proc = ctx.Process(
                target=_helper,
                args=(
                    h + 1,
                    str(source),
                    str(parts_dir / f"part{h + 1}.pdf"),
                    jobs,
                    str(png_dir) if png_dir else None,
                    dpi,
                    counter,
                    messages,
                ),
                daemon=True,
            )
            proc.start()
            procs.append(proc)
        # The contents pages open this process's file (one set of font subsets for both).
        parts[0] = _Part(parts_dir / "part0.pdf", png_dir, dpi, fig)
        contents(parts[0].pdf)
        n_contents = parts[0].count = parts[0].pdf.pages
        where: dict[int, tuple[int, int]] = {}
        stamp_at: dict[int, tuple[int, int]] = {}
        pngs: dict[int, Path] = {}

        def note(part: int, info: dict[str, Any]) -> None:
            where[info["position"]] = (part, info["page"])
            for sid, page in info["stamps"].items():
                stamp_at[sid] = (part, page)
            if info["png"]:
                pngs[info["position"]] = Path(info["png"])
            bar.step(info["designation"])

        finished = 0
        paths = {0: parts[0].path}

        def poll(block: bool) -> None:
            nonlocal finished
            import queue

            assert messages is not None
            while True:
                try:
                    msg = messages.get(timeout=0.2) if block else messages.get_nowait()
                except queue.Empty:
                    dead = [p for p in procs if p.exitcode not in (None, 0)]
                    if dead:
                        raise RuntimeError(
                            f"a page-drawing process died (exit code {dead[0].exitcode})"
                        ) from None
                    if block and finished < helpers:
                        continue
                    return
                kind = msg[0]
                if kind == "page":
                    note(msg[1], msg[2])
                elif kind == "done":
                    finished += 1
                    paths[msg[1]] = Path(msg[2])
                    if block and finished == helpers:
                        return
                else:
                    raise RuntimeError(f"drawing the motor pages failed: {msg[2]}")

        while True:
            with counter.get_lock():
                i = counter.value
                counter.value += 1
            if i >= len(jobs):
                break
            note(0, parts[0].draw(jobs[i], nomos[i]))
            if helpers:
                poll(block=False)
        parts[0].close()
        if helpers:
            poll(block=True)
            for proc in procs:
                proc.join()
        if len(where) != len(jobs):
            raise RuntimeError(f"{len(jobs) - len(where)} motor pages were not drawn")
        _join(n_contents, paths, jobs, where, stamp_at, out, title)
        return [pngs[j.position] for j in jobs if j.position in pngs]
    finally:
        for part in parts.values():
            part.pdf.close(complete=False)
        for proc in procs:
            if proc.is_alive():
                proc.terminate()
                proc.join()
        shutil.rmtree(parts_dir, ignore_errors=True)


def _mp_context(*, start: bool = False) -> Any:
    """Helper processes start from a fork server that has imported matplotlib and rocketgram
    once (where the platform has one), else spawned: never forked from this process, whose
    threads (the engine's thread pool) a fork would not carry over. ``start``: start the
    fork server now, without waiting for its imports (the first helper's start waits)."""
    import multiprocessing

    if "forkserver" in multiprocessing.get_all_start_methods():
        from multiprocessing import forkserver

        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(
            [
                "rocketgram.render",
                "rocketgram.plot",
                "matplotlib.figure",
                "matplotlib.backends.backend_pdf",
                "matplotlib.backends.backend_agg",
            ]
        )
        if start:
            forkserver.ensure_running()
        return ctx
    return multiprocessing.get_context("spawn")


def _helper(
    part: int,
    source: str,
    out: str,
    jobs: list[_Job],
    png_dir: str | None,
    dpi: int,
    counter: Any,
    messages: Any,
) -> None:
    """Helper process: draws jobs (the next one from ``counter``) of ``source`` into ``out``
    and reports each on ``messages``; then ``("done", part, out)``, or ``("error", part,
    traceback)``."""
    import traceback

    try:
        with _pdf_settings():
            results = open_results(source)
            drawer = _Part(Path(out), Path(png_dir) if png_dir else None, dpi)
            while True:
                with counter.get_lock():
                    i = counter.value
                    counter.value += 1
                if i >= len(jobs):
                    break
                job = jobs[i]
                messages.put(("page", part, drawer.draw(job, results[job.index].nomogram)))
            drawer.close()
        messages.put(("done", part, out))
    except Exception:  # noqa: BLE001 - any failure goes to the parent, which raises it
        messages.put(("error", part, traceback.format_exc()))


def _join(
    n_contents: int,
    paths: dict[int, Path],
    jobs: list[_Job],
    where: dict[int, tuple[int, int]],
    stamp_at: dict[int, tuple[int, int]],
    out: Path,
    title: str,
) -> None:
    """Writes ``out``: the contents (the first ``n_contents`` pages of part 0), then each
    motor page with its stamps under it. A stamp is its page's content as a form XObject
    (with that page's resources), drawn on every page it belongs to by a short content
    stream put before the page's own."""
    import pypdf
    from pypdf.generic import ArrayObject, DecodedStreamObject, DictionaryObject, NameObject

    writer = pypdf.PdfWriter()
    readers = {part: pypdf.PdfReader(str(path)) for part, path in paths.items()}
    for index in range(n_contents):
        writer.add_page(readers[0].pages[index])
    xobjects = {
        sid: _form_xobject(writer, readers[part].pages[page])
        for sid, (part, page) in stamp_at.items()
    }
    for job in jobs:
        part, index = where[job.position]
        page = writer.add_page(readers[part].pages[index])
        resources = DictionaryObject(_dict(page["/Resources"]))
        named = DictionaryObject(_dict(resources.get("/XObject", DictionaryObject())))
        draw = []
        for sid in job.stamps:
            name = NameObject(f"/RgStamp{sid}")
            named[name] = xobjects[sid]
            draw.append(f"q {name} Do Q")
        resources[NameObject("/XObject")] = named
        page[NameObject("/Resources")] = resources
        prefix = DecodedStreamObject()
        prefix.set_data((" ".join(draw) + "\n").encode("ascii"))
        # raw_get: the reference, not the stream (a stream must stay an indirect object).
        old = page.raw_get("/Contents")
        own = list(old.get_object()) if isinstance(old.get_object(), ArrayObject) else [old]
        page[NameObject("/Contents")] = ArrayObject([writer._add_object(prefix), *own])
    writer.add_metadata(
        {"/Title": title, "/Creator": "rocketgram", "/CreationDate": _pdf_date(creation_date())}
    )
    with open(out, "wb") as fh:
        writer.write(fh)


def _dict(obj: Any) -> dict[Any, Any]:
    """A PDF dictionary, resolved if it is a reference."""
    return dict(obj.get_object())


def _form_xobject(writer: Any, page: Any) -> Any:
    """A page of another PDF as a form XObject in ``writer`` (its content and resources,
    its media box as bounding box); returns the indirect reference."""
    from pypdf.generic import ArrayObject, DecodedStreamObject, FloatObject, NameObject

    contents = page["/Contents"].get_object()
    streams = list(contents) if isinstance(contents, ArrayObject) else [contents]
    form = DecodedStreamObject()
    form.set_data(b"\n".join(s.get_object().get_data() for s in streams))
    form[NameObject("/Type")] = NameObject("/XObject")
    form[NameObject("/Subtype")] = NameObject("/Form")
    form[NameObject("/BBox")] = ArrayObject([FloatObject(v) for v in page.mediabox])
    form[NameObject("/Resources")] = page["/Resources"].clone(writer)
    return writer._add_object(form.flate_encode())


class _Pdf:
    """A PDF file written one figure per page, as ``PdfPages.savefig`` would (the PDF
    backend's renderer, at 72 dpi), but with :func:`_text_renderer`'s renderer: the same
    pages, with every distinct text laid out once per file."""

    def __init__(self, path: Path) -> None:
        from matplotlib.backends import backend_pdf

        pdf_file: Any = backend_pdf.PdfFile
        self.file: Any = pdf_file(str(path))
        self.pages = 0
        #: Text operators by text, font and options, for this file (see _text_renderer).
        self.texts: dict[Any, bytes] = {}

    def page(self, fig: Figure) -> None:
        """Draws ``fig`` as the next page."""
        from matplotlib.backends import backend_mixed

        mixed: Any = backend_mixed.MixedModeRenderer
        dpi = fig.dpi
        fig.dpi = 72  # PDF points per inch, as the PDF backend draws
        try:
            width, height = fig.get_size_inches()
            self.file.newPage(width, height)
            try:
                renderer = mixed(
                    fig,
                    width,
                    height,
                    dpi,
                    _text_renderer()(self.file, dpi, height, width, self.texts),
                )
                fig.draw(renderer)
                renderer.finalize()
            finally:
                self.file.endStream()
                self.pages += 1
        finally:
            fig.dpi = dpi

    def close(self, *, complete: bool = True) -> None:
        """Finishes the file (``complete=False``: only closes it, after a failure)."""
        if self.file is None:
            return
        if complete:
            self.file.finalize()
        self.file.close()
        self.file = None


class _Recorder:
    """Stands in for a PDF file's content stream: keeps what is written."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []

    def write(self, data: bytes) -> None:
        self.parts.append(data)


@functools.lru_cache(maxsize=1)
def _text_renderer() -> Any:
    """matplotlib's PDF renderer with reused text (a class, made on first use so that
    matplotlib is imported only when drawing).

    - Text metrics are remembered per process by string, font properties and math mode
      (they depend on nothing else at the PDF backend's fixed 72 dpi).
    - A plain text (no mathtext, no URL, embedded fonts) is drawn once per file through the
      backend itself at the origin, unrotated, into a recorder; that operator sequence is
      then written for every occurrence inside ``q <rotation and position> cm ... Q``, the
      matrix the backend itself puts before the glyphs. Colour and opacity are set before,
      as the backend does. The glyphs were registered for the file's font subsets by the
      first drawing.

    ``tests/python/test_render.py`` checks that pages drawn so keep their text and
    operators against the backend's own output.
    """
    import matplotlib
    from matplotlib.backends import backend_pdf

    op: Any = backend_pdf.Op
    base: Any = backend_pdf.RendererPdf
    metrics: dict[Any, Any] = {}

    class TextRenderer(base):  # type: ignore[misc]
        def __init__(
            self,
            file: Any,
            image_dpi: float,
            height: float,
            width: float,
            texts: dict[Any, bytes],
        ) -> None:
            super().__init__(file, image_dpi, height, width)
            self._texts = texts

        def get_text_width_height_descent(self, s: str, prop: Any, ismath: Any) -> Any:
            key = (s, prop.copy(), ismath)
            found = metrics.get(key)
            if found is None:
                found = metrics[key] = super().get_text_width_height_descent(s, prop, ismath)
            return found

        def draw_text(
            self,
            gc: Any,
            x: float,
            y: float,
            s: str,
            prop: Any,
            angle: float,
            ismath: Any = False,
            mtext: Any = None,
        ) -> None:
            if (
                ismath
                or gc.get_url() is not None
                or matplotlib.rcParams["pdf.use14corefonts"]
                or not hasattr(self.file, "currentstream")
            ):
                super().draw_text(gc, x, y, s, prop, angle, ismath, mtext)
                return
            features = language = None
            if mtext is not None:
                features = getattr(mtext, "get_fontfeatures", lambda: None)()
                language = getattr(mtext, "get_language", lambda: None)()
            key = (s, prop.copy(), matplotlib.rcParams["pdf.fonttype"], features, language)
            # Colour and opacity first, so that the recorded operators hold none.
            self.check_gc(gc, gc._rgb)
            body = self._texts.get(key)
            if body is None:
                stream, recorder = self.file.currentstream, _Recorder()
                self.file.currentstream = recorder
                try:
                    super().draw_text(gc, 0.0, 0.0, s, prop, 0.0, ismath, mtext)
                finally:
                    self.file.currentstream = stream
                body = self._texts[key] = b"".join(recorder.parts)
            a = math.radians(angle)
            cos, sin = math.cos(a), math.sin(a)
            self.file.output(op.gsave, cos, sin, -sin, cos, x, y, op.concat_matrix)
            self.file.write(body)
            self.file.output(op.grestore)

    return TextRenderer
