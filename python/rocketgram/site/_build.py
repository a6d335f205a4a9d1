"""Builds the site folder (see :mod:`rocketgram.site` for the layout and the data format)."""

from __future__ import annotations

import base64
import html
import json
import math
import os
import re
import shutil
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from rocketgram._core import (
    DEFAULT_GRID_POINTS,
    FLAG_NO_LIFTOFF,
    LevelLine,
    NomogramRecord,
    Results,
    __version__,
    open_results,
    standard_density,
    surface,
)
from rocketgram.exceptions import RocketgramError
from rocketgram.masks import MASKS, mask_regions, traced
from rocketgram.plot import APEX_TIME_COLOR, APOGEE_COLOR, DELAY_COLOR, DRAG_COLOR

FORMAT = "rocketgram-site"
#: Version of the data layout documented in :mod:`rocketgram.site`.
VERSION = 2
#: Bézier control points and polylines are stored as ``round(coordinate * COORD_SCALE)``,
#: the coordinate normalised to the plot (0 to 1 across each axis).
COORD_SCALE = 10_000
#: Code of a grid point without value (no liftoff) in a quantised surface.
NO_VALUE = 65_535

#: The stated error of the page's readout (assets/surface.js) against the engine, over the
#: flying region (grid cells whose four corners lift off) of every AeroTech motor at the
#: records' default grid (``DEFAULT_GRID_POINTS`` per axis): relative in apogee, absolute in time to apogee (s).
#: Measured by benches/site_interpolation.py (numbers in benches/README.md); asserted by
#: tests/python/test_site_browser.py::test_readout_within_stated_error.
INTERPOLATION_BOUND = {"apogee_rel": 0.005, "apex_time_s": 0.05}

MARKER = "rocketgram-site.json"
ASSETS = ("rocketgram.css", "units.js", "surface.js", "rocket.js", "index.js", "chart.js")


class SiteError(RocketgramError, ValueError):
    """The site cannot be written: no records, or the target is not a site folder."""


@dataclass(frozen=True)
class SiteReport:
    """What :func:`write_site` wrote."""

    #: The site folder.
    path: Path
    #: Motor pages written.
    motors: int
    #: Files written.
    files: int
    #: Total size of the files, bytes.
    bytes: int
    #: Wall time, s.
    seconds: float


def _json(value: Any) -> str:
    """Compact JSON that is safe inside ``<script>`` (no ``</`` or ``<!--``)."""
    text = json.dumps(value, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _slug(record: NomogramRecord) -> str:
    safe = re.sub(r"[^A-Za-z0-9.\-]+", "_", f"{record.manufacturer_abbrev}-{record.designation}")
    return safe.strip("_.") or f"motor-{record.index}"


def _axis(values: np.ndarray, scale: str, nodes: list[float]) -> dict[str, Any]:
    return {
        "lo": float(values[0]),
        "hi": float(values[-1]),
        "n": len(values),
        "scale": scale,
        "nodes": [int(p) if p == int(p) else p for p in nodes],
    }


def _quantise(values: np.ndarray, valid: np.ndarray) -> dict[str, Any]:
    """16-bit codes of a surface (row-major, mass fastest); NO_VALUE where not ``valid``."""
    good = values[valid]
    lo = float(good.min()) if good.size else 0.0
    hi = float(good.max()) if good.size else 0.0
    step = (hi - lo) / (NO_VALUE - 1) if hi > lo else 1.0
    codes = np.full(values.shape, NO_VALUE, dtype="<u2")
    codes[valid] = np.clip(np.rint((values[valid] - lo) / step), 0, NO_VALUE - 1)
    return {
        "offset": lo,
        "step": step,
        "codes": base64.b64encode(codes.tobytes()).decode("ascii"),
    }


#: Grid positions, in grid steps from each end of both axes, where the site adds engine values
#: to the record's grid: next to the chart's edges the interpolation's 4-point stencil is
#: one-sided, and on the lightest, slickest rockets (Mach above 0.8) its error there was up to
#: twice the stated bound; halving the step in the two outer cells brings the edge below the
#: interior (benches/site_interpolation.py).
EDGE_NODES = (0.5, 1.5)

_ENGINE_KEYS = ("site_altitude", "model", "temperature_offset", "g0", "gravity", "rho")


def _at(lo: float, hi: float, n: int, log: bool, pos: float) -> float:
    """The value at fractional grid position ``pos`` of an axis of ``n`` points."""
    if log:
        return float(10.0 ** (math.log10(lo) + pos * (math.log10(hi) - math.log10(lo)) / (n - 1)))
    return lo + pos * (hi - lo) / (n - 1)


def uniform_runs(positions: list[float]) -> list[list[float]]:
    """Sorted positions split into runs of equal steps (each run is one engine grid)."""
    runs: list[list[float]] = []
    for p in positions:
        run = runs[-1] if runs else None
        if run is None or (len(run) >= 2 and not math.isclose(p - run[-1], run[1] - run[0])):
            runs.append([p])
        else:
            run.append(p)
    return runs


def engine_grid(
    record: NomogramRecord, runs_m: list[list[float]], runs_k: list[list[float]]
) -> tuple[list[float], list[float], dict[str, np.ndarray]]:
    """The engine's apogee, apex time and flags on a tensor grid of fractional grid positions
    (in steps of the record's grid, in the chart's coordinates), on the record's site and
    model. Each axis is given as runs of evenly spaced positions; each pair of runs is one
    :func:`rocketgram.surface`, except the record's whole grid, taken from the record.
    Returns the sorted positions of each axis and the values on them (K rows)."""
    pos_m = sorted({p for run in runs_m for p in run})
    pos_k = sorted({p for run in runs_k for p in run})
    s = record.nomogram.surfaces
    nm, nk = len(s.mass_kg), len(s.k_kg_m)
    log = s.k_scale == "log"
    m_lo, m_hi = float(s.mass_kg[0]), float(s.mass_kg[-1])
    k_lo, k_hi = float(s.k_kg_m[0]), float(s.k_kg_m[-1])
    col = {p: i for i, p in enumerate(pos_m)}
    row = {p: j for j, p in enumerate(pos_k)}
    shape = (len(pos_k), len(pos_m))
    out: dict[str, np.ndarray] = {
        "apogee_m": np.zeros(shape),
        "apex_time_s": np.zeros(shape),
        "flags": np.zeros(shape, dtype=np.uint8),
    }
    kw = record.nomogram_kwargs()
    engine = {key: kw[key] for key in _ENGINE_KEYS}
    whole_m = [float(i) for i in range(nm)]
    whole_k = [float(j) for j in range(nk)]
    for ms in runs_m:
        for ks in runs_k:
            if ms == whole_m and ks == whole_k:
                sub: Any = s
            elif len(ms) == 1 or len(ks) == 1:
                raise ValueError("engine_grid: every run needs two positions at least")
            else:
                sub = surface(
                    record.motor,
                    grid=(len(ms), len(ks)),
                    mass_range=(
                        _at(m_lo, m_hi, nm, False, ms[0]),
                        _at(m_lo, m_hi, nm, False, ms[-1]),
                    ),
                    k_range=(_at(k_lo, k_hi, nk, log, ks[0]), _at(k_lo, k_hi, nk, log, ks[-1])),
                    k_scale=s.k_scale,
                    **engine,
                )
            jj = np.array([row[p] for p in ks])[:, None]
            ii = np.array([col[p] for p in ms])[None, :]
            out["apogee_m"][jj, ii] = sub.apogee_m
            out["apex_time_s"][jj, ii] = sub.apex_time_s
            out["flags"][jj, ii] = sub.flags
    return pos_m, pos_k, out


def node_runs(n: int) -> list[list[float]]:
    """The site's nodes on an axis of ``n`` grid points, as runs of even steps: the grid
    points, and :data:`EDGE_NODES` from both ends (none on grids under 8 points)."""
    runs = [[float(i) for i in range(n)]]
    if n >= 8:
        runs += [[float(p) for p in EDGE_NODES], [n - 1.0 - p for p in reversed(EDGE_NODES)]]
    return runs


def node_positions(n: int) -> list[float]:
    """The site's node positions on an axis of ``n`` grid points (sorted)."""
    return sorted({p for run in node_runs(n) for p in run})


def _refined(record: NomogramRecord) -> tuple[list[float], list[float], dict[str, np.ndarray]]:
    """The record's surfaces on its grid plus :data:`EDGE_NODES` near both ends of both axes
    (computed by the engine): node positions of the mass and K axes, and the apogee, apex
    time and flags on them (K rows, mass columns)."""
    s = record.nomogram.surfaces
    return engine_grid(record, node_runs(len(s.mass_kg)), node_runs(len(s.k_kg_m)))


def _hatch_angle(hatch: str) -> int | None:
    """The SVG hatch direction (degrees) of a matplotlib hatch: ``/`` 45, ``\\`` -45."""
    if not hatch:
        return None
    return 45 if hatch[0] == "/" else -45


def _masks_block(record: NomogramRecord) -> list[dict[str, Any]]:
    """Every mask of :data:`rocketgram.masks.MASKS` with its region (see the data layout)."""
    nomo = record.nomogram
    frame = _Frame(record)
    regions = {r.mask.name: r for r in mask_regions(nomo)} if traced(nomo) else None
    out = []
    for mask in MASKS:
        entry: dict[str, Any] = {
            "name": mask.name,
            "bit": mask.bit,
            "class": mask.css,
            "hatch": _hatch_angle(mask.hatch),
            "traced": regions is not None,
            "loops": [],
            "boundary": [],
            # Old records: the flag's grid cells are the whole region.
            "cells": regions is None,
        }
        region = None if regions is None else regions.get(mask.name)
        if region is not None:
            entry["loops"] = [frame.piece(loop) for loop in region.loops]
            entry["boundary"] = [frame.piece(piece) for piece in region.boundary]
            entry["cells"] = region.cells is not None
        out.append(entry)
    return out


def _surface_block(record: NomogramRecord) -> dict[str, Any]:
    nomo = record.nomogram
    s = nomo.surfaces
    nodes_m, nodes_k, v = _refined(record)
    valid = (
        (v["flags"] & FLAG_NO_LIFTOFF == 0)
        & np.isfinite(v["apogee_m"])
        & np.isfinite(v["apex_time_s"])
    )
    motor = record.motor
    return {
        "mass": _axis(s.mass_kg, "linear", nodes_m),
        "k": _axis(s.k_kg_m, s.k_scale, nodes_k),
        "density_kg_m3": nomo.site_density_kg_m3,
        "burn_time_s": motor.burn_time_s,
        "delays_s": list(motor.delays_s),
        "apogee_m": _quantise(v["apogee_m"], valid),
        "apex_time_s": _quantise(v["apex_time_s"], valid),
        "flags": base64.b64encode(np.ascontiguousarray(v["flags"]).tobytes()).decode("ascii"),
        "heaviest_liftoff_mass_kg": nomo.heaviest_liftoff_mass_kg,
        "masks": _masks_block(record),
    }


class _Frame:
    """Chart coordinates normalised to the plot, times COORD_SCALE, as integers."""

    def __init__(self, record: NomogramRecord) -> None:
        s = record.nomogram.surfaces
        self.log = s.k_scale == "log"
        self.x0, self.x1 = float(s.mass_kg[0]), float(s.mass_kg[-1])
        self.y0, self.y1 = self._y(float(s.k_kg_m[0])), self._y(float(s.k_kg_m[-1]))

    def _y(self, k: Any) -> Any:
        return np.log10(k) if self.log else k

    def ints(self, m: np.ndarray, k: np.ndarray) -> list[int]:
        x = (np.asarray(m, dtype=float) - self.x0) / (self.x1 - self.x0)
        y = (self._y(np.asarray(k, dtype=float)) - self.y0) / (self.y1 - self.y0)
        xy = np.rint(np.column_stack([x, y]) * COORD_SCALE)
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        return [int(v) for v in xy.astype(np.int64).ravel()]

    def piece(self, control: np.ndarray) -> list[int]:
        """Cubic segments ``(n_seg, 4, 2)`` as a ``PIECE`` (flat control points)."""
        points = np.concatenate([control[:1, 0], control[:, 1:].reshape(-1, 2)])
        return self.ints(points[:, 0], points[:, 1])

    def line(self, line: LevelLine) -> dict[str, Any]:
        pieces = []
        for piece in line.pieces:
            control = np.asarray(piece.control, dtype=float)  # (n_seg, 4, 2)
            if len(control) == 0:
                continue
            pieces.append(self.piece(control))
        return {"target": line.target, "pieces": pieces}


def _delays_text(delays: list[float], plugged: bool) -> str:
    text = ", ".join(f"{d:g}" for d in delays)
    if plugged:
        text = f"{text}, P" if text else "P"
    return text or "-"


def _row(record: NomogramRecord, slug: str) -> dict[str, Any]:
    m = record.motor
    return {
        "slug": slug,
        "page": f"motors/{slug}.html",
        "manufacturer": m.manufacturer,
        "manufacturer_abbrev": m.manufacturer_abbrev,
        "designation": m.designation,
        "common_name": m.common_name,
        "impulse_class": m.impulse_class,
        "total_impulse_ns": m.total_impulse_ns,
        "burn_time_s": m.burn_time_s,
        "average_thrust_n": m.average_thrust_n,
        "diameter_mm": round(m.diameter_m * 1e3, 3),
        "delays_s": list(m.delays_s),
        "plugged": m.plugged,
        "loaded_mass_kg": m.loaded_mass_kg,
        "propellant_mass_kg": m.propellant_mass_kg,
    }


def _site(records: list[NomogramRecord]) -> dict[str, Any] | None:
    sites = {
        (r.site_altitude_m, r.site_density_kg_m3, r.temperature_offset_k, r.model) for r in records
    }
    if len(sites) != 1:
        return None
    alt, rho, dt, model = sites.pop()
    return {"altitude_m": alt, "density_kg_m3": rho, "temperature_offset_k": dt, "model": model}


def _chart_data(
    record: NomogramRecord,
    row: dict[str, Any],
    site: dict[str, Any] | None,
    prev: dict[str, Any] | None,
    nxt: dict[str, Any] | None,
) -> dict[str, Any]:
    nomo = record.nomogram
    motor = record.motor
    frame = _Frame(record)
    best = {}
    for key, curve in (("apogee", nomo.best_mass_apogee), ("apex_time", nomo.best_mass_apex_time)):
        best[key] = frame.ints(curve.mass_kg, curve.k_kg_m) if len(curve) > 1 else []
    t = np.asarray(motor.time_s, dtype=float)
    f = np.asarray(motor.thrust_n, dtype=float)
    return {
        "format": FORMAT,
        "version": VERSION,
        "motor": row,
        "details": {
            "motor_type": motor.motor_type,
            "length_m": motor.length_m,
            "peak_thrust_n": motor.peak_thrust_n,
            "source_file": os.path.basename(record.source_file),
            "source_sha256": record.source_sha256,
            "data_source": record.data_source,
            "motor_id": record.motor_id,
        },
        "site": {
            "altitude_m": nomo.site_altitude_m,
            "density_kg_m3": nomo.site_density_kg_m3,
            "temperature_offset_k": nomo.temperature_offset_k,
            "model": nomo.model,
        }
        if site is None
        else site,
        "surface": _surface_block(record),
        "thrust": {
            "t": [round(float(v), 4) for v in t],
            "f": [round(float(v), 2) for v in f],
        },
        "lines": {
            "apogee": [frame.line(ln) for ln in nomo.apogee_lines],
            "apex_time": [frame.line(ln) for ln in nomo.apex_time_lines],
            "delays": [
                {
                    "delay_s": d.delay_s,
                    "tolerance_s": d.tolerance_s,
                    "center": frame.line(d.center),
                    "early": frame.line(d.early_edge),
                    "late": frame.line(d.late_edge),
                }
                for d in nomo.delay_lines
            ],
        },
        "best_mass": best,
        "prev": {"page": f"{prev['slug']}.html", "designation": prev["designation"]}
        if prev
        else None,
        "next": {"page": f"{nxt['slug']}.html", "designation": nxt["designation"]} if nxt else None,
        "atmosphere": _atmosphere(nomo.temperature_offset_k, nomo.site_altitude_m),
        "interpolation": INTERPOLATION_BOUND,
    }


def _atmosphere(temperature_offset_k: float, site_m: float) -> dict[str, list[float]]:
    """The standard atmosphere's density from sea level to 2 km above the site (at least
    6 km), for the helper's altitude panel."""
    h = np.linspace(0.0, max(6000.0, site_m + 2000.0), 61)
    rho = standard_density(h, temperature_offset=temperature_offset_k)
    return {"h_m": [float(v) for v in h], "rho": [round(float(v), 5) for v in rho]}


def _css_colours() -> str:
    """The colours of rocketgram.plot and rocketgram.masks as CSS custom properties (one home:
    those modules)."""
    lines = [
        f"  --apogee: {APOGEE_COLOR};",
        f"  --apex-time: {APEX_TIME_COLOR};",
        f"  --delay: {DELAY_COLOR};",
        f"  --drag: {DRAG_COLOR};",
    ]
    lines += [f"  --mask-{m.css}: {m.color};" for m in MASKS]
    rules = [
        f".mask.{m.css} {{ fill: var(--mask-{m.css}); fill-opacity: {m.alpha:g}; }}\n"
        f".mask-edge.{m.css} {{ stroke: var(--mask-{m.css}); }}\n"
        for m in MASKS
    ]
    return ":root {\n" + "\n".join(lines) + "\n}\n" + "".join(rules)


def _page(title: str, body: str, data_id: str, data: str, scripts: list[str], base: str) -> str:
    tags = "\n".join(f'<script src="{base}assets/{s}"></script>' for s in scripts)
    return f"""<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="rocketgram {html.escape(__version__)}">
<title>{html.escape(title)}</title>
<link rel="icon" href="data:,">
<link rel="stylesheet" href="{base}assets/rocketgram.css">
</head>
<body>
{body}
<script type="application/json" id="{data_id}">{data}</script>
{tags}
</body>
</html>
"""


def _legend_masks() -> str:
    return "".join(
        f'<li><span class="swatch mask {m.css}"></span>{html.escape(m.label)}</li>' for m in MASKS
    )


def _rocket_form(open_: bool) -> str:
    return f"""<details class="rocket-box" id="rocket-box"{" open" if open_ else ""}>
<summary>Your rocket: <span id="rocket-summary">none entered</span></summary>
<form class="rocket" id="rocket-form" autocomplete="off">
  <div class="fields">
    <label>dry mass <span class="hint" data-hint="mass">kg (or 850 g)</span>
      <input name="mass" inputmode="decimal" placeholder="e.g. 1.2"></label>
    <label>body diameter <span class="hint" data-hint="diameter">mm</span>
      <input name="diameter" inputmode="decimal" placeholder="e.g. 54"></label>
    <label>Cd <span class="hint">drag coeff.</span>
      <input name="cd" inputmode="decimal" placeholder="e.g. 0.5"></label>
    <label>units <span class="hint">&nbsp;</span>
      <select name="units"><option value="metric">metric</option>
      <option value="imperial">imperial</option></select></label>
    <div class="rocket-actions">
      <button type="submit">Show</button>
      <button type="button" id="rocket-clear">Clear</button>
      <a id="rocket-link" class="share" href="#" hidden>link to this rocket</a>
    </div>
  </div>
  <p class="rocket-error" id="rocket-error" role="alert"></p>
</form>
</details>"""


def _bound_text() -> str:
    b, n = INTERPOLATION_BOUND, DEFAULT_GRID_POINTS
    return (
        f"Readouts are interpolated from each chart's grid (bicubic in the chart's "
        f"coordinates): within {b['apogee_rel'] * 100:g} % of the engine's apogee and "
        f"{b['apex_time_s']:g} s of its time to apogee wherever the rocket flies, measured "
        f"over every AeroTech motor at the default {n} × {n} grid."
    )


def _index_page(title: str, catalog: str, count: int) -> str:
    body = f"""<header class="top">
  <h1>{html.escape(title)}</h1>
  <p class="lede">{count} motors. Enter your rocket: the table shows, for every motor, how
  high it goes, when it reaches apogee and which delay fits. Open a motor for its chart
  (apogee green, time to apogee red, sold delays blue) and point at it.</p>
</header>
<main>
{_rocket_form(True)}
<p class="guide-note" id="guide-note" hidden></p>
<section class="filters" aria-label="filter the motors">
  <label class="search">search <input type="search" id="search" placeholder="J350, K185W, 38 mm…"></label>
  <label>diameter <select id="filter-diameter"><option value="">all</option></select></label>
  <label>class <select id="filter-class"><option value="">all</option></select></label>
  <label class="check" id="fits-box" hidden><input type="checkbox" id="filter-fits">
    only motors this rocket flies on</label>
  <span class="count" id="count" aria-live="polite"></span>
</section>
<div class="table-wrap">
<table id="motors">
<thead><tr></tr></thead>
<tbody></tbody>
</table>
</div>
<p class="note">Delays: P = plugged (no ejection charge). Guide column: the rocket's liftoff
mass is its dry mass plus the loaded motor; K = ρ·A·Cd at the launch site. {_bound_text()}</p>
</main>
<footer>rocketgram {html.escape(__version__)} · computed with the {html.escape("engine")} of
rocketgram; works offline.</footer>"""
    return _page(
        title, body, "rg-catalog", catalog, ["units.js", "surface.js", "rocket.js", "index.js"], ""
    )


def _chart_page(data: dict[str, Any], title: str) -> str:
    row = data["motor"]
    name = f"{row['manufacturer']} {row['designation']}"
    common = (
        f' <span class="common">({html.escape(row["common_name"])})</span>'
        if row["common_name"] and row["common_name"] != row["designation"]
        else ""
    )
    body = f"""<header class="top chart-top">
  <nav class="crumbs"><a href="../index.html" id="back">← all motors</a>
  <span class="pn"><a id="prev" hidden>‹ prev</a> <a id="next" hidden>next ›</a></span></nav>
  <h1>{html.escape(name)}{common}</h1>
  <p class="motor-data" id="motor-data"></p>
</header>
<main class="chart-main">
{_rocket_form(False)}
<section class="readout" id="readout" aria-live="polite">
  <p class="readout-hint">Point at the chart (or tap it) for the apogee, the time to apogee
  and the delay at that mass and K.</p>
</section>
<div class="chart-row">
<div class="chart-col">
<figure class="chart" id="chart"></figure>
<ul class="legend" id="legend">
  <li><span class="swatch line apogee"></span>apogee above the site (m)</li>
  <li><span class="swatch line apex-time"></span>time to apogee from ignition (s)</li>
  <li><span class="swatch line delay"></span>sold delay: ejection exactly at apogee</li>
  <li><span class="swatch band"></span>delay ± 1 s: ejection within 1 s of apogee</li>
  <li><span class="swatch line best-apogee"></span>mass of the highest apogee, per K</li>
  <li><span class="swatch line best-apex-time"></span>mass of the longest time to apogee, per K</li>
  {_legend_masks()}
</ul>
</div>
<section class="helper">
  <figure id="helper"></figure>
  <h2>K from the body diameter and Cd</h2>
  <p>K = ρ·A·Cd with A = π d²/4: find the diameter and Cd on the left panel, follow that A·Cd
  curve (cm²) to the ray with the same number on the right panel, and read K at the launch
  site's air density (dashed): the same K as the chart's axis.</p>
</section>
</div>
<section class="thrust">
  <h2>Thrust curve</h2>
  <figure id="thrust"></figure>
</section>
<p class="note">{_bound_text()} Source: <span id="source"></span>.</p>
</main>
<footer>rocketgram {html.escape(__version__)} · {html.escape(title)}</footer>"""
    return _page(
        f"{name} · {title}",
        body,
        "rg-chart",
        _json(data),
        ["units.js", "surface.js", "rocket.js", "chart.js"],
        "../",
    )


def _records(
    results: Results | Iterable[NomogramRecord] | str | os.PathLike[str],
) -> list[NomogramRecord]:
    if isinstance(results, (str, os.PathLike)):
        results = open_results(results)
    records = list(results)
    for r in records:
        if not isinstance(r, NomogramRecord):
            raise TypeError(
                f"write_site takes the records of rocketgram.open_results, not {type(r).__name__}"
            )
    if not records:
        raise SiteError("write_site: no records to write")
    return records


def _check_target(target: Path) -> None:
    """A folder may be replaced only if it is empty or a site written here before."""
    if target.exists():
        if not target.is_dir():
            raise SiteError(f"{target} exists and is not a folder")
        if any(target.iterdir()) and not (target / MARKER).is_file():
            raise SiteError(
                f"{target} is a folder that is not a rocketgram site (no {MARKER}); "
                "name a new or empty folder"
            )


def _write(path: Path, text: str) -> int:
    data = text.encode("utf-8")
    path.write_bytes(data)
    return len(data)


def write_site(
    results: Results | Iterable[NomogramRecord] | str | os.PathLike[str],
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
) -> SiteReport:
    """Writes the static site of a results file into the folder ``path``.

    The site is built in a temporary folder beside ``path`` and renamed onto it at the end;
    an existing site there (a folder with ``rocketgram-site.json``) is replaced, anything else
    is refused, so an interrupted run leaves the previous site whole.

    Parameters
    ----------
    results : Results, iterable of NomogramRecord, or a path
        From :func:`rocketgram.open_results` (or the results file itself).
    path : str or os.PathLike
        The site folder.
    title : str, optional
        Heading of the index; default names the manufacturers.

    Returns
    -------
    SiteReport

    Raises
    ------
    SiteError
        No records, or ``path`` is a file or a folder that is not a rocketgram site.
    ResultsFileError, MissingFileError
        ``results`` is a path that is not a readable results file.
    OSError
        The folder cannot be written.
    """
    started = time.monotonic()
    records = _records(results)
    target = Path(path)
    _check_target(target)
    if title is None:
        makers = sorted({r.manufacturer for r in records})
        title = (
            "rocketgram charts: "
            + ", ".join(makers[:4])
            + (f" and {len(makers) - 4} more" if len(makers) > 4 else "")
        )

    slugs: list[str] = []
    seen: set[str] = set()
    for r in records:
        slug = _slug(r)
        if slug.lower() in seen:
            slug = f"{slug}-{r.index}"
        seen.add(slug.lower())
        slugs.append(slug)
    rows = [_row(r, s) for r, s in zip(records, slugs)]
    site = _site(records)

    target.parent.mkdir(parents=True, exist_ok=True)
    temp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent))
    files = 0
    size = 0
    try:
        (temp / "motors").mkdir()
        (temp / "assets").mkdir()
        assets = resources.files("rocketgram.site") / "assets"
        for name in ASSETS:
            text = (assets / name).read_text(encoding="utf-8")
            if name == "rocketgram.css":
                text = _css_colours() + text
            size += _write(temp / "assets" / name, text)
            files += 1
        surfaces = []
        for i, (record, row) in enumerate(zip(records, rows)):
            data = _chart_data(
                record,
                row,
                site,
                rows[i - 1] if i > 0 else None,
                rows[i + 1] if i + 1 < len(rows) else None,
            )
            surfaces.append(data["surface"])
            size += _write(temp / "motors" / f"{row['slug']}.html", _chart_page(data, title))
            files += 1
        catalog = {
            "format": FORMAT,
            "version": VERSION,
            "title": title,
            "site": site,
            "interpolation": INTERPOLATION_BOUND,
            "motors": rows,
        }
        size += _write(temp / "index.html", _index_page(title, _json(catalog), len(rows)))
        size += _write(
            temp / "surfaces.js",
            "RG.receiveSurfaces("
            + _json({"format": FORMAT, "version": VERSION, "surfaces": surfaces})
            + ");\n",
        )
        size += _write(
            temp / MARKER,
            json.dumps(
                {
                    "format": FORMAT,
                    "version": VERSION,
                    "generator": __version__,
                    "motors": len(rows),
                },
                indent=1,
            )
            + "\n",
        )
        files += 3
        os.chmod(temp, 0o755)
        _replace(temp, target)
    except BaseException:
        shutil.rmtree(temp, ignore_errors=True)
        raise
    return SiteReport(
        path=target,
        motors=len(rows),
        files=files,
        bytes=size,
        seconds=time.monotonic() - started,
    )


def _replace(temp: Path, target: Path) -> None:
    """Renames ``temp`` onto ``target``; an existing site is moved aside first and removed
    after (a folder cannot be renamed onto a non-empty one)."""
    old: Path | None = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
        os.rmdir(old)
        os.rename(target, old)
    try:
        os.rename(temp, target)
    except BaseException:
        if old is not None:
            os.rename(old, target)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def site_size(path: str | os.PathLike[str]) -> int:
    """Total size in bytes of the files under ``path``."""
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file())
