"""Many nomograms into one PDF (and PNGs): a contents page, then one A4 page per motor.

:func:`render_pdf` is what ``python -m rocketgram render`` runs; it takes the records of
:func:`rocketgram.open_results` or nomograms from :func:`rocketgram.nomogram` alike. It needs
matplotlib (the ``plot`` extra) but not pyplot: the pages are drawn on one reused
``Figure`` and saved with the PDF and Agg backends directly.

With ``source`` and ``workers``, worker processes draw the motor pages and pypdf joins them
(``--jobs`` on the command line; every core by default).

Time: the 307 AeroTech pages took about 82 s of CPU drawn one after the other (0.27 s a page),
before light compression and TrueType fonts cut 25-30 % more. By profile, 55 % is saving the page (half of that matplotlib's
PDF text output, about 100 texts a page, most of the rest axes and ticks) and 45 % building
it (label placement more than half of that). Already cut: mathtext
(re-parsed on every page, since each PDF renderer has its own parser cache), tick creation
(the panels are reused from page to page), automatic title and axis-label placement,
``add_patch``'s data-limit scan of every Bézier segment, one ``contourf`` per delay band.
"""

from __future__ import annotations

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

from rocketgram._core import Nomogram, NomogramRecord, open_results

if TYPE_CHECKING:
    from matplotlib.figure import Figure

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
    #: Pages in it: contents pages plus one per motor.
    pages: int
    #: Contents pages at the front.
    contents_pages: int
    #: The PNGs, one per motor page, in page order (empty without ``png_dir``).
    pngs: tuple[Path, ...]
    #: Wall time, s.
    seconds: float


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
            filled = int(round(width * frac))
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
    fig.text(
        0.94, 0.93, f"contents {page}/{pages}", fontsize=9, ha="right", color="#555555"
    )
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
    fig.text(0.06, 0.045, "delays: P = plugged (no ejection charge)", fontsize=7.5,
             color="#555555")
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
        (0.055, y - h / 2), 0.89, h, transform=fig.transFigure, fc="#eef1f5", ec="none",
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
        The results file ``records`` were read from. With it and ``workers > 1`` the motor
        pages are drawn by that many processes, each reading the file itself, and joined
        with pypdf (if pypdf is missing, or for fewer than two pages per worker, the pages
        are drawn here, one after the other).
    workers : int, default 1
        Processes drawing motor pages (see ``source``).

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
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    from rocketgram import plot

    started = time.monotonic()
    items = list(records)
    nomos = [_nomogram_of(r) for r in items]
    if not nomos:
        raise ValueError("render_pdf: no records to render")
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    png_path = Path(png_dir) if png_dir is not None else None
    if png_path is not None:
        png_path.mkdir(parents=True, exist_ok=True)

    n_contents = math.ceil(len(nomos) / CONTENTS_ROWS)
    first_page = n_contents + 1
    rows = [_contents_row(first_page + i, n) for i, n in enumerate(nomos)]
    if title is None:
        makers = sorted({n.motor.manufacturer for n in nomos})
        title = f"rocketgram nomograms: {', '.join(makers[:4])}" + (
            f" and {len(makers) - 4} more" if len(makers) > 4 else ""
        )

    fig = Figure(figsize=A4_LANDSCAPE)
    FigureCanvasAgg(fig)
    bar = _Progress(len(nomos), progress)
    fd, temp_name = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=".part", dir=target.parent
    )
    os.close(fd)
    pngs: list[Path] = []

    def contents(pdf: Any) -> None:
        for c in range(n_contents):
            chunk = rows[c * CONTENTS_ROWS : (c + 1) * CONTENTS_ROWS]
            _contents_page(fig, chunk, c + 1, n_contents, title)
            pdf.savefig(fig)

    parallel = (
        source is not None
        and workers > 1
        and len(nomos) >= 2 * workers
        and all(isinstance(r, NomogramRecord) for r in items)
        and _have_pypdf()
    )
    try:
        with _pdf_settings():
            if parallel:
                assert source is not None
                indices = [r.index for r in items if isinstance(r, NomogramRecord)]
                pngs = _parallel_pages(
                    Path(source), indices, first_page, contents, Path(temp_name), title,
                    png_path, dpi, bar, workers,
                )
            else:
                with PdfPages(
                    temp_name, metadata={"Title": title, "Creator": "rocketgram"}
                ) as pdf:
                    contents(pdf)
                    for i, nomo in enumerate(nomos):
                        plot.nomogram(nomo, fig=fig)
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
        pages=n_contents + len(nomos),
        contents_pages=n_contents,
        pngs=tuple(pngs),
        seconds=time.monotonic() - started,
    )


def _have_pypdf() -> bool:
    try:
        import pypdf  # noqa: F401
    except ImportError:
        return False
    return True


def _parallel_pages(
    source: Path,
    indices: list[int],
    first_page: int,
    contents: Any,
    out: Path,
    title: str,
    png_dir: Path | None,
    dpi: int,
    bar: _Progress,
    workers: int,
) -> list[Path]:
    """Draws the motor pages in ``workers`` processes, in chunks of consecutive pages, each
    chunk into its own PDF; then joins the contents and the chunks, in order, into ``out``."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    import pypdf
    from matplotlib.backends.backend_pdf import PdfPages

    # Small chunks keep the progress bar moving; each chunk repeats its font subsets.
    size = max(1, min(16, math.ceil(len(indices) / (4 * workers))))
    chunks = [indices[i : i + size] for i in range(0, len(indices), size)]
    parts = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        contents_pdf = parts / "contents.pdf"
        with PdfPages(contents_pdf) as pdf:
            contents(pdf)
        chunk_pdfs = [parts / f"{k:05d}.pdf" for k in range(len(chunks))]
        pngs: list[list[Path]] = [[] for _ in chunks]
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = {
                pool.submit(
                    _render_chunk, str(source), chunk, first_page + k * size,
                    str(chunk_pdfs[k]), str(png_dir) if png_dir else None, dpi,
                ): k
                for k, chunk in enumerate(chunks)
            }
            for done in as_completed(futures):
                designations, written = done.result()
                pngs[futures[done]] = [Path(p) for p in written]
                for d in designations:
                    bar.step(d)
        writer = pypdf.PdfWriter()
        for part in (contents_pdf, *chunk_pdfs):
            writer.append(str(part))
        writer.add_metadata({"/Title": title, "/Creator": "rocketgram"})
        with open(out, "wb") as fh:
            writer.write(fh)
    finally:
        shutil.rmtree(parts, ignore_errors=True)
    return [p for chunk in pngs for p in chunk]


#: Per worker process: the open results files and the reused figure.
_WORKER: dict[str, Any] = {}


def _render_chunk(
    source: str, indices: list[int], first_page: int, out: str, png_dir: str | None, dpi: int
) -> tuple[list[str], list[str]]:
    """Worker: the motor pages of records ``indices`` of ``source`` into the PDF ``out``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    from rocketgram import plot

    results = _WORKER.get(source)
    if results is None:
        results = _WORKER[source] = open_results(source)
    fig = _WORKER.get("figure")
    if fig is None:
        fig = _WORKER["figure"] = Figure(figsize=A4_LANDSCAPE)
        FigureCanvasAgg(fig)
    designations: list[str] = []
    pngs: list[str] = []
    with _pdf_settings(), PdfPages(out) as pdf:
        for j, i in enumerate(indices):
            nomo = results[i].nomogram
            plot.nomogram(nomo, fig=fig)
            pdf.savefig(fig)
            if png_dir is not None:
                path = os.path.join(png_dir, png_name(first_page + j, nomo))
                fig.savefig(path, dpi=dpi, format="png")
                pngs.append(path)
            designations.append(nomo.motor.designation)
    return designations, pngs
