"""The catalogue as a static web site: an index of the motors and one interactive chart each.

:func:`write_site` is what ``python -m rocketgram site results.mcap -o site/`` runs. The site is
one folder of static files that works opened from disk (``file://``) and from any static web
server, offline: no build step, no network at view time, no framework. Pages are plain HTML;
the charts are drawn by small classic scripts (``assets/*.js``) as SVG from the records'
Bézier control points, so the web chart shows the same exact curves as the PDF page.

Why classic scripts and embedded data: Chromium (and Firefox) treat a ``file://`` page as
an opaque origin, so ``<script type="module">`` and ``fetch()`` of a JSON file beside the page
are refused there (CORS). Classic ``<script src>`` loads work, so each page's data is JSON
embedded in the page (``<script type="application/json">``), and the large data the index
needs only once a rocket is entered is a script that hands its JSON to the page.

Folder layout
-------------
::

    index.html              the motor table; data: <script id="rg-catalog"> (below)
    surfaces.js             every motor's surfaces, for the index's guide column:
                            RG.receiveSurfaces({...}) (loaded when a rocket is entered)
    motors/<slug>.html      one chart per motor; data: <script id="rg-chart"> (below)
    assets/                 rocketgram.css (colours from rocketgram.plot and
                            rocketgram.masks), units.js,
                            surface.js, rocket.js, index.js, chart.js
    rocketgram-site.json    marker with the format and version (write_site only replaces
                            an existing folder that has it)

Data layout, version 2 (``"format": "rocketgram-site", "version": 2`` in every block below)
-------------------------------------------------------------------------------------------
Version 2 added ``heaviest_liftoff_mass_kg`` and ``masks`` to ``SURFACE`` (version 1 drew the
masks from the grid flags only).

Units are SI throughout: kg, m, s, N, N·s, ``K`` in kg/m at the launch site.

``rg-catalog`` (index.html)::

    {format, version, title, site: SITE, interpolation: ERROR, motors: [ROW, ...]}

``ROW``: ``{slug, page, manufacturer, manufacturer_abbrev, designation, common_name,
impulse_class, total_impulse_ns, burn_time_s, average_thrust_n, diameter_mm, delays_s,
plugged, loaded_mass_kg, propellant_mass_kg}``; ``page`` is the chart's path relative to
the index. ``SITE``: ``{altitude_m, density_kg_m3, temperature_offset_k, model}`` when all
records share them (else ``null``, and each surface block has its density).
``ERROR``: the stated interpolation bound (:data:`INTERPOLATION_BOUND`).

``surfaces.js``: ``RG.receiveSurfaces({format, version, surfaces: [SURFACE, ...]})``, in the
order of ``motors``.

``SURFACE`` (one motor's surfaces on the record's grid)::

    {mass: AXIS, k: AXIS, density_kg_m3, burn_time_s, delays_s,
     apogee_m: QUANT, apex_time_s: QUANT, flags: BASE64,
     heaviest_liftoff_mass_kg, masks: [MASK, ...]}

``AXIS``: ``{lo, hi, n, scale}`` with ``scale`` ``"linear"`` or ``"log"``: ``n`` points
evenly spaced in the chart coordinate (the value, or its log10) from ``lo`` to ``hi``.
``QUANT``: ``{offset, step, codes}``; ``codes`` is base64 of ``n_k x n_m`` little-endian
uint16, row-major with the mass index fastest (row ``j`` is ``K[j]``); the value is
``offset + step * code``; code 65535 means no value (no liftoff). The step is the range
over 65534, under 2e-5 of the largest value. ``flags``: base64 of ``n_k x n_m`` bytes in
the same order, the bits of ``rocketgram.FLAG_*`` (1 thrust-to-weight below 5, 2 Mach above
0.8, 4 no liftoff). The coast time (ideal delay) is ``apex_time_s - burn_time_s``: the
record's coast surface is exactly that (checked by tests/python/test_site.py).
``heaviest_liftoff_mass_kg``: heavier rockets do not lift off (``null`` for a record without
limit lines: results files of schema version 1).

``MASK`` (one per entry of :data:`rocketgram.masks.MASKS`, in that order)::

    {name, bit, class, hatch, traced, loops: [PIECE, ...], boundary: [PIECE, ...], cells}

``name`` is the mask's (``"no_liftoff"``, ``"low_thrust_to_weight"``, ``"high_mach"``), ``bit``
its flag bit, ``class`` its CSS class (colour ``--mask-<class>``), ``hatch`` the direction of
its hatching in degrees (45, -45) or ``null``. ``traced``: the record has limit lines; then the
region is the nonzero-winding interior of ``loops`` (closed pieces, flagged side on their left:
the limit lines joined along the chart's border, see :func:`rocketgram.masks.mask_regions`),
``boundary`` the limit-line pieces that bound it (drawn as lines), and ``cells`` says that the
region also holds the grid points with the flag that are lighter than
``heaviest_liftoff_mass_kg`` (rockets that sink back before burnout, known per grid point
only). Without limit lines ``loops`` and ``boundary`` are empty and ``cells`` is true: the
region is the flag's grid cells.

``rg-chart`` (motors/<slug>.html)::

    {format, version, motor: ROW, details: {...}, site: SITE, surface: SURFACE,
     thrust: {t: [...], f: [...]}, lines: LINES, best_mass: {apogee: PTS, apex_time: PTS},
     prev, next, interpolation: ERROR}

``LINES``: ``{apogee: [LINE, ...], apex_time: [LINE, ...], delays: [{delay_s, tolerance_s,
center: LINE, early: LINE, late: LINE}, ...]}``; ``LINE``: ``{target, pieces: [PIECE, ...]}``.
A ``PIECE`` is a flat list of integers ``[x0, y0, x1, y1, x2, y2, x3, y3, x4, ...]``: the
Bézier control points of its cubic segments (each segment's end is the next one's start),
in the chart's coordinates normalised to the plot (0 at ``lo``, 1 at ``hi`` of each axis)
and multiplied by :data:`COORD_SCALE` (1e-4 of the plot width, 0.1 px at 1000 px; control
points may lie a little outside 0 to 1). ``PTS`` (best-mass curves): ``[x0, y0, x1, y1,
...]`` in the same coordinates, a polyline.
"""

from __future__ import annotations

from rocketgram.site._build import (
    COORD_SCALE,
    FORMAT,
    INTERPOLATION_BOUND,
    VERSION,
    SiteError,
    SiteReport,
    write_site,
)

__all__ = [
    "COORD_SCALE",
    "FORMAT",
    "INTERPOLATION_BOUND",
    "VERSION",
    "SiteError",
    "SiteReport",
    "write_site",
]
