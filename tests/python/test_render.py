"""The catalogue PDF: stamped layers, reused text and helper processes change how pages are
written, not what they show. Each test compares against matplotlib's own PDF output of
the same figures (``PdfPages.savefig``, the path used when pypdf is missing): the same
text at the same places, the same path geometry."""

from __future__ import annotations

import collections
import math
from pathlib import Path
from typing import Any

import pytest

import rocketgram
from rocketgram import render

pypdf = pytest.importorskip("pypdf")

#: Operators that build or paint paths (the geometry of a page).
PATH_OPS = {b"m", b"l", b"c", b"v", b"y", b"h", b"re", b"S", b"s", b"f", b"f*", b"B", b"B*", b"n"}


def placed_texts(page: Any) -> collections.Counter[tuple[str, float, float, float]]:
    """Every shown string with its page position and direction (pypdf follows form
    XObjects, so stamped text counts where it lands)."""
    found: collections.Counter[tuple[str, float, float, float]] = collections.Counter()

    def visit(text: str, cm: Any, tm: Any, _font: Any, _size: Any) -> None:
        if not text.strip():
            return
        x = tm[4] * cm[0] + tm[5] * cm[2] + cm[4]
        y = tm[4] * cm[1] + tm[5] * cm[3] + cm[5]
        a = tm[0] * cm[0] + tm[1] * cm[2]
        b = tm[0] * cm[1] + tm[1] * cm[3]
        found[(text, round(x, 2), round(y, 2), round(math.degrees(math.atan2(b, a)), 2))] += 1

    page.extract_text(visitor_text=visit)
    return found


def geometry(reader: Any, page: Any) -> collections.Counter[tuple[bytes, tuple[float, ...]]]:
    """The path operators of a page and of the form XObjects it draws, with operands."""
    from pypdf.generic import ContentStream

    ops: collections.Counter[tuple[bytes, tuple[float, ...]]] = collections.Counter()

    def collect(content: Any, resources: Any) -> None:
        xobjects = resources.get("/XObject", {}) if resources is not None else {}
        for operands, op in ContentStream(content, reader).operations:
            if op in PATH_OPS:
                ops[(op, tuple(round(float(v), 3) for v in operands))] += 1
            elif op == b"Do":
                form = xobjects[operands[0]].get_object()
                if form.get("/Subtype") == "/Form":
                    collect(form, form.get("/Resources"))

    collect(page.get_contents(), page["/Resources"])
    return ops


@pytest.fixture(scope="module")
def nomograms(catalog: rocketgram.Catalog) -> list[rocketgram.Nomogram]:
    # Two diameters (two frames), with and without delays (two legends), J350W twice
    # (its stamps are reused by the second page).
    names = ("J350W", "H128W", "M1297W", "J350W")
    return [rocketgram.nomogram(catalog.find(n, manufacturer="AeroTech"), grid=24) for n in names]


@pytest.fixture(scope="module")
def reference(
    nomograms: list[rocketgram.Nomogram], tmp_path_factory: pytest.TempPathFactory
) -> Path:
    """The same pages through matplotlib's PdfPages (the path taken without pypdf)."""
    out = tmp_path_factory.mktemp("reference") / "reference.pdf"
    have = render._have_pypdf
    render._have_pypdf = lambda: False  # type: ignore[assignment]
    try:
        render.render_pdf(nomograms, out, progress=False)
    finally:
        render._have_pypdf = have  # type: ignore[assignment]
    return out


def test_stamped_pages_show_what_matplotlib_draws(
    nomograms: list[rocketgram.Nomogram], reference: Path, tmp_path: Path
) -> None:
    out = tmp_path / "stamped.pdf"
    report = render.render_pdf(nomograms, out, progress=False)
    assert report.pages == 5 and report.contents_pages == 1
    ref, got = pypdf.PdfReader(str(reference)), pypdf.PdfReader(str(out))
    assert len(got.pages) == len(ref.pages) == 5
    for i in range(5):
        assert placed_texts(got.pages[i]) == placed_texts(ref.pages[i]), f"page {i + 1}"
        assert geometry(got, got.pages[i]) == geometry(ref, ref.pages[i]), f"page {i + 1}"
    # The motor pages carry the stamps (frame and legend), not copies of them: the second
    # J350W page draws the same two form XObjects as the first.
    forms = []
    for page in got.pages[1:]:
        xobjects = page["/Resources"]["/XObject"]
        forms.append({xobjects.raw_get(name).idnum for name in xobjects})
    assert all(len(f) == 2 for f in forms)
    assert forms[0] == forms[3] and forms[0] != forms[2]
    assert got.metadata.title == "rocketgram nomograms: AeroTech"


def test_reused_text_is_written_as_the_backend_writes_it(tmp_path: Path) -> None:
    """Repeated, rotated and differently coloured texts through render._Pdf against
    PdfPages: the same strings at the same places and directions."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 4))
    FigureCanvasAgg(fig)
    for k in range(12):
        fig.text(
            0.1 + 0.07 * k,
            0.2 + 0.05 * k,
            ("3000 m", "delay 6 s", "ρ·A·Cd")[k % 3],
            rotation=(0, 33, -71.5, 90)[k % 4],
            fontsize=(7, 9)[k % 2],
            color=("#1a8a2e", "#c8102e")[k % 2],
            weight=("normal", "bold")[k % 2],
        )
    with render._pdf_settings():
        mine = render._Pdf(tmp_path / "mine.pdf")
        mine.page(fig)
        mine.page(fig)
        mine.close()
        with PdfPages(tmp_path / "theirs.pdf") as pdf:
            pdf.savefig(fig)
            pdf.savefig(fig)
    ours, theirs = pypdf.PdfReader(tmp_path / "mine.pdf"), pypdf.PdfReader(tmp_path / "theirs.pdf")
    for i in range(2):
        expected = placed_texts(theirs.pages[i])
        assert sum(expected.values()) >= 12  # "ρ·A·Cd" is shown in two runs (two subsets)
        assert placed_texts(ours.pages[i]) == expected


def test_helper_processes_give_the_same_pdf(
    catalog: rocketgram.Catalog, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    source = tmp_path / "three.mcap"
    rocketgram.write_nomograms(catalog, source, motors=["G339N", "J350W", "K185W"], grid=16)
    records = list(rocketgram.open_results(source))
    alone = render.render_pdf(records, tmp_path / "alone.pdf", progress=False)
    # One page per process is enough here (the threshold keeps helpers for big runs).
    monkeypatch.setattr(render, "MIN_PAGES_PER_PROCESS", 1)
    png = tmp_path / "png"
    shared = render.render_pdf(
        records,
        tmp_path / "shared.pdf",
        progress=False,
        source=source,
        workers=3,
        png_dir=png,
        dpi=30,
    )
    a, b = pypdf.PdfReader(alone.pdf), pypdf.PdfReader(shared.pdf)
    assert len(a.pages) == len(b.pages) == 4
    for i in range(4):
        assert placed_texts(b.pages[i]) == placed_texts(a.pages[i]), f"page {i + 1}"
    assert [p.name for p in shared.pngs] == [
        render.png_name(2 + i, r.nomogram) for i, r in enumerate(records)
    ]
    assert all(p.stat().st_size > 1000 for p in shared.pngs)


def test_a_failing_helper_fails_the_render_and_leaves_no_pdf(
    catalog: rocketgram.Catalog, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    source = tmp_path / "two.mcap"
    rocketgram.write_nomograms(catalog, source, motors=["G339N", "J350W"], grid=16)
    records = list(rocketgram.open_results(source))
    source.unlink()  # the helper reads the file itself: it fails, this process does not
    monkeypatch.setattr(render, "MIN_PAGES_PER_PROCESS", 1)
    out = tmp_path / "out.pdf"
    with pytest.raises(RuntimeError, match="two.mcap"):
        render.render_pdf(records, out, progress=False, source=source, workers=2)
    assert list(tmp_path.iterdir()) == [], "no PDF, no temporary file"


def test_a_reused_figure_draws_what_a_new_one_draws(
    nomograms: list[rocketgram.Nomogram], tmp_path: Path
) -> None:
    """The level lines and labels of a nomogram drawn on a figure that held another one reuse
    that one's artists (``plot._Reuse``): each page is byte for byte the page of the same
    nomogram drawn on a new figure, with more and with fewer labels than the page before."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    from rocketgram import plot

    def new_figure() -> Figure:
        fig = Figure(figsize=render.A4_LANDSCAPE)
        FigureCanvasAgg(fig)
        return fig

    order = [nomograms[i] for i in (2, 1, 0, 2)]  # M1297W, H128W, J350W, M1297W
    shared = new_figure()
    counts, kept = [], []
    with (
        render._pdf_settings(),
        PdfPages(tmp_path / "new.pdf") as new,
        PdfPages(tmp_path / "reused.pdf") as reused,
    ):
        for nomo in order:
            fig = plot.nomogram(nomo, fig=new_figure())
            new.savefig(fig)
            plot.nomogram(nomo, fig=shared)
            reused.savefig(shared)
            labels = shared.axes[0]._rocketgram_labels  # type: ignore[attr-defined]
            counts.append(len(labels))
            kept.append(labels[0])
    assert len(set(counts)) > 1, "the pages differ in their number of labels"
    assert kept[0] is kept[1] is kept[2], "the label artists are reused"
    a, b = pypdf.PdfReader(tmp_path / "new.pdf"), pypdf.PdfReader(tmp_path / "reused.pdf")
    for i in range(len(order)):
        assert b.pages[i].get_contents().get_data() == a.pages[i].get_contents().get_data(), i
