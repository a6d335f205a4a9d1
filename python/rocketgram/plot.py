"""matplotlib drawings of rocketgram results (install the ``plot`` extra).

matplotlib is imported inside the functions, so ``import rocketgram`` stays light. The
functions never call ``plt.show()``; they return the Figure (or Axes) to save or show.

- :func:`nomogram`: the chart of one motor (the paper's figure 1): drag panels on the left,
  the apogee and apex-time level lines over liftoff mass and ``K`` on the right.
- :func:`flight`: height, velocity and acceleration of one flight over time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from rocketgram._core import standard_density

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from rocketgram._core import FlightResult, LevelLine, Motor, Nomogram

__all__ = ["flight", "nomogram", "level_line_path"]

#: Colours of the chart: apogee lines green, apex-time lines red (as in the paper).
APOGEE_COLOR = "#1a8a2e"
APEX_TIME_COLOR = "#c8102e"
DELAY_COLOR = "#1f4e9c"
DRAG_COLOR = "#555555"


def level_line_path(line: LevelLine) -> list[Any]:
    """The pieces of a level line as ``matplotlib.path.Path`` objects, one per piece.

    Each segment's four Bézier control points become one ``MOVETO``/``CURVE4`` run, so the
    drawn curve is exactly the spline (nothing is re-sampled). The control points are exact in
    chart coordinates (linear mass, the surfaces' ``K`` scale): use them on such axes.
    """
    from matplotlib.path import Path

    paths = []
    for piece in line.pieces:
        control = piece.control  # (n_seg, 4, 2)
        if len(control) == 0:
            continue
        vertices = [control[0, 0]]
        codes = [Path.MOVETO]
        for seg in control:
            vertices.extend([seg[1], seg[2], seg[3]])
            codes.extend([Path.CURVE4, Path.CURVE4, Path.CURVE4])
        paths.append(Path(np.asarray(vertices, dtype=float), codes))
    return paths


def _round_levels(lo: float, hi: float, count: int) -> list[float]:
    """About ``count`` round (1-2-5) values within ``[lo, hi]``, for a log-spaced family."""
    out: list[float] = []
    exp = math.floor(math.log10(lo)) - 1
    while 10.0**exp <= hi * 10:
        for mant in (1.0, 2.0, 5.0):
            v = mant * 10.0**exp
            if lo <= v <= hi:
                out.append(v)
        exp += 1
    if len(out) > count:
        step = math.ceil(len(out) / count)
        out = out[::step]
    return out


def _format_value(v: float) -> str:
    return f"{v:g}"


def _motor_title(motor: Motor, nomo: Nomogram) -> str:
    delays = ", ".join(_format_value(d) for d in motor.delays_s) or "none"
    if motor.plugged:
        delays += " (also plugged)" if motor.delays_s else " (plugged)"
    return (
        f"{motor.manufacturer} {motor.designation}:  "
        f"$I_{{tot}}$ = {motor.total_impulse_ns:.1f} N s,  "
        f"$F_{{avg}}$ = {motor.average_thrust_n:.1f} N,  "
        f"$t_B$ = {motor.burn_time_s:.2f} s,  "
        f"$m_p$ = {motor.propellant_mass_kg * 1e3:.0f} g,  "
        f"loaded {motor.loaded_mass_kg * 1e3:.0f} g,  "
        f"delays {delays} s\n"
        f"site {nomo.site_altitude_m:.0f} m, "
        f"$\\rho$ = {nomo.site_density_kg_m3:.4f} kg/m³, model {nomo.model}"
    )


class _Labels:
    """Greedy label placement: each label goes to the point of its line farthest (in axes
    fractions) from the labels placed before it, the chart edges and the legend corner."""

    def __init__(self, ax: Axes) -> None:
        self.ax = ax
        self.placed: list[tuple[float, float]] = []

    def _to_axes(self, xy: Any) -> Any:
        display = self.ax.transData.transform(xy)
        return self.ax.transAxes.inverted().transform(display)

    def add(self, line: LevelLine, color: str, text: str, gid: str) -> None:
        points = [p.support for p in line.pieces if len(p.support) > 0]
        if not points:
            return
        data = np.concatenate(points)
        uv = self._to_axes(data)
        inside = (uv[:, 0] > 0.04) & (uv[:, 0] < 0.96) & (uv[:, 1] > 0.04) & (uv[:, 1] < 0.96)
        legend = (uv[:, 0] > 0.6) & (uv[:, 1] > 0.7)
        ok = inside & ~legend
        if not ok.any():
            ok = np.ones(len(uv), dtype=bool)
        score = np.full(len(uv), 1.0)
        for pu, pv in self.placed:
            # Labels are wider than tall: weigh horizontal distance less.
            dist = np.hypot((uv[:, 0] - pu) / 2.0, uv[:, 1] - pv)
            score = np.minimum(score, dist)
        score[~ok] = -1.0
        i = int(np.argmax(score))
        self.placed.append((float(uv[i, 0]), float(uv[i, 1])))
        x, y = data[i]
        self.ax.annotate(
            text,
            (x, y),
            color=color,
            fontsize=7,
            ha="center",
            va="center",
            gid=gid,
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85},
            zorder=6,
        )


def _draw_lines(
    ax: Axes,
    lines: Sequence[LevelLine],
    *,
    color: str,
    symbol: str,
    labels: _Labels | None,
    linewidth: float = 1.1,
    linestyle: str = "-",
) -> int:
    """Draws level lines exactly from their control points; returns the number of paths."""
    from matplotlib.patches import PathPatch

    count = 0
    for line in lines:
        for path in level_line_path(line):
            ax.add_patch(
                PathPatch(
                    path,
                    fill=False,
                    edgecolor=color,
                    linewidth=linewidth,
                    linestyle=linestyle,
                    gid=f"level:{line.quantity}:{line.target:g}",
                    zorder=4,
                )
            )
            count += 1
        if labels is not None:
            text = f"{symbol} {_format_value(line.target)} {line.unit}"
            labels.add(line, color, text, gid=f"label:{line.quantity}:{line.target:g}")
    return count


def _shade_flags(ax: Axes, nomo: Nomogram) -> list[Any]:
    """Hatches the invalid regions; returns legend handles."""
    from matplotlib.patches import Patch

    s = nomo.surfaces
    mass, k = s.mass_kg, s.k_kg_m
    handles: list[Any] = []
    regions = [
        (s.no_liftoff, "#404040", "", 0.35, "no liftoff (thrust never exceeds weight)"),
        (s.low_thrust_to_weight, "#808080", "////", 0.12, "thrust-to-weight < 5 (unsafe)"),
        (s.high_mach, "#d08000", "\\\\\\\\", 0.12, "max. Mach > 0.8 (constant $c_w$ not credible)"),
    ]
    for mask, color, hatch, alpha, label in regions:
        if not mask.any():
            continue
        ax.contourf(
            mass,
            k,
            mask.astype(float),
            levels=[0.5, 1.5],
            colors=[color],
            alpha=alpha,
            hatches=[hatch] if hatch else None,
            zorder=1,
        )
        handles.append(Patch(facecolor=color, alpha=max(alpha, 0.3), hatch=hatch, label=label))
    return handles


def _drag_panels(
    ax_d: Axes, ax_rho: Axes, ax_atm: Axes, nomo: Nomogram, k_lo: float, k_hi: float
) -> None:
    """The left part of the chart: diameter and ``c_w`` give ``A c_w``; times ``rho`` gives K."""
    motor = nomo.motor
    rho_site = nomo.site_density_kg_m3
    rho_lo, rho_hi = 0.55, 1.30
    rho_lo = min(rho_lo, 0.9 * rho_site)
    rho_hi = max(rho_hi, 1.05 * rho_site)
    # A c_w levels whose K at any density of the panel lies in the chart.
    acw_levels = _round_levels(k_lo / rho_hi, k_hi / rho_lo, 9)

    # Diameter over c_w: curves A c_w = const.
    cw = np.linspace(0.2, 1.2, 200)
    d_motor_mm = motor.diameter_m * 1e3
    d_lo, d_hi = 0.8 * d_motor_mm, 4.5 * d_motor_mm
    for acw in acw_levels:
        d_mm = np.sqrt(4.0 * acw / (math.pi * cw)) * 1e3
        ax_d.plot(cw, d_mm, color=DRAG_COLOR, linewidth=0.8)
        inside = np.nonzero((d_mm > d_lo) & (d_mm < d_hi))[0]
        if len(inside):
            j = inside[len(inside) // 2]
            ax_d.annotate(
                f"{acw * 1e4:g}",
                (cw[j], d_mm[j]),
                fontsize=6,
                color=DRAG_COLOR,
                ha="center",
                va="center",
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none"},
            )
    ax_d.set_xlim(0.2, 1.2)
    ax_d.set_ylim(d_lo, d_hi)
    ax_d.set_xlabel("drag coefficient $c_w$")
    ax_d.set_ylabel("body diameter $d$ (mm)")
    ax_d.set_title("$A\\,c_w$ (cm²), $A = \\pi d^2/4$", fontsize=8)
    ax_d.grid(True, linewidth=0.3, alpha=0.5)

    # K over rho: rays K = rho A c_w, sharing the K axis with the main panel.
    rho = np.linspace(rho_lo, rho_hi, 50)
    for acw in acw_levels:
        ax_rho.plot(rho, rho * acw, color=DRAG_COLOR, linewidth=0.8)
        y = rho_hi * acw
        if k_lo <= y <= k_hi:
            ax_rho.annotate(
                f"{acw * 1e4:g}",
                (rho_hi, y),
                fontsize=6,
                color=DRAG_COLOR,
                ha="right",
                va="bottom",
            )
    ax_rho.axvline(rho_site, color=DELAY_COLOR, linestyle="--", linewidth=0.9)
    ax_rho.set_xlim(rho_lo, rho_hi)
    ax_rho.set_xlabel("air density $\\rho$ (kg/m³)")
    ax_rho.set_ylabel("$K = \\rho\\,A\\,c_w$ at the site (kg/m)")
    ax_rho.grid(True, linewidth=0.3, alpha=0.5)

    # Standard atmosphere above the density panel: site altitude -> density.
    h_top = max(4000.0, nomo.site_altitude_m + 1500.0)
    h = np.linspace(0.0, h_top, 120)
    rho_h = standard_density(h, temperature_offset=nomo.temperature_offset_k)
    ax_atm.plot(rho_h, h / 1e3, color=DRAG_COLOR, linewidth=1.0)
    ax_atm.plot(
        [rho_lo, rho_site, rho_site],
        [nomo.site_altitude_m / 1e3, nomo.site_altitude_m / 1e3, 0.0],
        color=DELAY_COLOR,
        linestyle="--",
        linewidth=0.9,
    )
    ax_atm.annotate(
        f"site {nomo.site_altitude_m:.0f} m\n$\\rho$ = {rho_site:.3f}",
        (rho_site, nomo.site_altitude_m / 1e3),
        xytext=(4, 4),
        textcoords="offset points",
        fontsize=6,
        color=DELAY_COLOR,
    )
    ax_atm.set_xlim(rho_lo, rho_hi)
    ax_atm.set_ylim(0.0, h_top / 1e3)
    ax_atm.set_ylabel("site altitude (km)")
    ax_atm.set_title("U.S. Standard Atmosphere 1976", fontsize=8)
    ax_atm.tick_params(labelbottom=False)
    ax_atm.grid(True, linewidth=0.3, alpha=0.5)


def nomogram(nomo: Nomogram, *, fig: Figure | None = None) -> Figure:
    """Draws the nomogram of one motor (the paper's figure 1) on an A4-landscape figure.

    Left: the rocket diameter over ``c_w`` gives ``A c_w``; the density panel (with the
    standard-atmosphere curve above it for the site altitude) turns it into ``K``, the
    vertical axis shared with the main panel. Main panel: liftoff mass (linear) by ``K``
    (the surfaces' scale, log by default), green ``h_S`` lines, red ``t_S`` lines, the delay
    lines with their tolerance bands, the invalid regions shaded, the best-mass curves.

    Parameters
    ----------
    nomo : Nomogram
        From :func:`rocketgram.nomogram`.
    fig : matplotlib.figure.Figure, optional
        Drawn into (cleared first); default a new 11.69 x 8.27 in figure.

    Returns
    -------
    matplotlib.figure.Figure
        Its main panel is ``fig.axes[0]``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if fig is None:
        fig = plt.figure(figsize=(11.69, 8.27))
    else:
        fig.clear()
    s = nomo.surfaces
    motor = nomo.motor
    mass, k = s.mass_kg, s.k_kg_m
    grid = fig.add_gridspec(
        2, 3, width_ratios=[1.0, 1.0, 4.2], height_ratios=[1.0, 3.6], wspace=0.08, hspace=0.06
    )
    ax = fig.add_subplot(grid[1, 2])
    ax_rho = fig.add_subplot(grid[1, 1], sharey=ax)
    ax_d = fig.add_subplot(grid[1, 0])
    ax_atm = fig.add_subplot(grid[0, 1], sharex=ax_rho)

    ax.set_yscale("log" if s.k_scale == "log" else "linear")
    ax.set_xlim(mass[0], mass[-1])
    ax.set_ylim(k[0], k[-1])

    handles = _shade_flags(ax, nomo)
    labels = _Labels(ax)

    # Delay bands (shaded from the coast-time grid) and their exact edges and centres.
    for d in nomo.delay_lines:
        lo, hi = d.delay_s - d.tolerance_s, d.delay_s + d.tolerance_s
        if s.coast_time_s.max() >= lo:
            ax.contourf(
                mass,
                k,
                np.where(s.no_liftoff, np.nan, s.coast_time_s),
                levels=[lo, hi],
                colors=[DELAY_COLOR],
                alpha=0.06,
                zorder=2,
            )
        _draw_lines(
            ax,
            [d.early_edge, d.late_edge],
            color=DELAY_COLOR,
            symbol="",
            labels=None,
            linewidth=0.5,
            linestyle=":",
        )
        _draw_lines(
            ax,
            [d.center],
            color=DELAY_COLOR,
            symbol="delay",
            labels=labels,
            linewidth=1.4,
            linestyle="--",
        )

    _draw_lines(
        ax,
        nomo.apogee_lines,
        color=APOGEE_COLOR,
        symbol="$h_S$",
        labels=labels,
    )
    _draw_lines(
        ax,
        nomo.apex_time_lines,
        color=APEX_TIME_COLOR,
        symbol="$t_S$",
        labels=labels,
    )

    for best, color, label in (
        (nomo.best_mass_apogee, APOGEE_COLOR, "best mass for $h_S$"),
        (nomo.best_mass_apex_time, APEX_TIME_COLOR, "best mass for $t_S$"),
    ):
        if len(best) > 1:
            ax.plot(best.mass_kg, best.k_kg_m, color=color, linestyle="-.", linewidth=1.6)
            handles.append(Line2D([], [], color=color, linestyle="-.", linewidth=1.6, label=label))

    handles = [
        Line2D([], [], color=APOGEE_COLOR, label="apogee $h_S$ above the site"),
        Line2D([], [], color=APEX_TIME_COLOR, label="time to apogee $t_S$ from ignition"),
        Line2D(
            [], [], color=DELAY_COLOR, linestyle="--", label="delay $t_S - t_B$ = sold delay"
        ),
        Patch(
            facecolor=DELAY_COLOR,
            alpha=0.2,
            label=f"delay band ±{nomo.delay_lines[0].tolerance_s:g} s"
            if nomo.delay_lines
            else "delay band",
        ),
        *handles,
    ]
    ax.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.9)

    ax.set_xlabel("liftoff mass $m$, motor loaded (kg)")
    ax.tick_params(labelleft=False, left=True, right=True, labelright=True)
    ax.yaxis.set_label_position("right")
    ax.set_ylabel("$K = \\rho\\,A\\,c_w$ at the site (kg/m)")
    if s.k_scale == "log":
        from matplotlib.ticker import LogFormatterSciNotation

        ax.yaxis.set_minor_formatter(
            LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(2, 0.4))
        )
        ax.tick_params(axis="y", which="minor", labelsize=7)
    ax.grid(True, which="major", linewidth=0.3, alpha=0.5)
    ax.grid(True, which="minor", linewidth=0.2, alpha=0.3)
    mp = motor.propellant_mass_kg

    def to_m0(m: Any) -> Any:
        return np.asarray(m, dtype=float) - mp

    def to_m(m0: Any) -> Any:
        return np.asarray(m0, dtype=float) + mp

    top = ax.secondary_xaxis("top", functions=(to_m0, to_m))
    top.set_xlabel(
        f"burnt-out mass $m_0 = m - m_p$ (kg), $m_p$ = {mp * 1e3:.0f} g", fontsize=8
    )
    top.tick_params(labelsize=7)

    _drag_panels(ax_d, ax_rho, ax_atm, nomo, float(k[0]), float(k[-1]))
    ax_rho.tick_params(labelleft=False)
    ax_rho.set_ylabel("")
    ax_d.set_ylabel("body diameter $d$ (mm)")

    fig.suptitle(_motor_title(motor, nomo), fontsize=10)
    fig.subplots_adjust(left=0.06, right=0.93, bottom=0.08, top=0.86)
    return fig


def flight(result: FlightResult, *, motor: Motor | None = None, fig: Figure | None = None) -> Figure:
    """Height, velocity and acceleration of one flight over time.

    Burnout ``t_B`` and apex ``t_S`` are marked, and when ``motor`` is given the times its
    sold delays fire (``t_B + delay``).

    Parameters
    ----------
    result : FlightResult
        From :func:`rocketgram.flight` with ``trajectory=True``.
    motor : Motor, optional
        The motor flown, for its delays.
    fig : matplotlib.figure.Figure, optional
        Drawn into (cleared first); default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        With three axes (height, velocity, acceleration).

    Raises
    ------
    ValueError
        The result has no trajectory.
    """
    import matplotlib.pyplot as plt

    traj = result.trajectory
    if traj is None:
        raise ValueError("the result has no trajectory: call rocketgram.flight(..., trajectory=True)")
    if fig is None:
        fig = plt.figure(figsize=(8.27, 8.0))
    else:
        fig.clear()
    axes = fig.subplots(3, 1, sharex=True)
    t = traj.t_s
    series = (
        (traj.h_m, "height above the site (m)"),
        (traj.v_m_s, "velocity (m/s)"),
        (traj.a_m_s2, "acceleration (m/s²)"),
    )
    for ax, (values, label) in zip(axes, series):
        ax.plot(t, values, color="black", linewidth=1.2)
        ax.set_ylabel(label)
        ax.grid(True, linewidth=0.3, alpha=0.5)
        ax.axvline(result.t_b, color=APEX_TIME_COLOR, linestyle="--", linewidth=0.9)
        ax.axvline(result.t_s, color=APOGEE_COLOR, linestyle="--", linewidth=0.9)
        if motor is not None:
            for d in motor.delays_s:
                ax.axvline(result.t_b + d, color=DELAY_COLOR, linestyle=":", linewidth=0.9)
    top = axes[0]
    top.annotate(
        f"burnout $t_B$ = {result.t_b:.2f} s", (result.t_b, 0.02), xycoords=("data", "axes fraction"),
        rotation=90, fontsize=7, color=APEX_TIME_COLOR, ha="right", va="bottom",
    )
    top.annotate(
        f"apex $t_S$ = {result.t_s:.2f} s, $h_S$ = {result.h_s:.0f} m",
        (result.t_s, 0.02), xycoords=("data", "axes fraction"),
        rotation=90, fontsize=7, color=APOGEE_COLOR, ha="right", va="bottom",
    )
    if motor is not None:
        for d in motor.delays_s:
            top.annotate(
                f"delay {d:g} s", (result.t_b + d, 0.98), xycoords=("data", "axes fraction"),
                rotation=90, fontsize=7, color=DELAY_COLOR, ha="right", va="top",
            )
    axes[-1].set_xlabel("time from ignition (s)")
    fig.suptitle(
        f"{result.designation}: liftoff mass {result.liftoff_mass_kg:.3f} kg, "
        f"K = {result.k_site_kg_m:.4g} kg/m, model {result.model}",
        fontsize=10,
    )
    return fig
