"""The units a reader sees on the charts and the guide pages: metric (m, kg, g, mm) or
imperial (ft, lb, oz, in). SI inside; values are converted only where they are shown.

The conversion factors are not written here: they are read once from the Rust unit parsers
(``rocketgram_io::units``, the one home of the unit definitions) by parsing one unit of each,
so the charts and ``rocketgram guide --units imperial`` cannot disagree.
``tests/python/test_chart_rocket.py`` checks them against the definitions of the units.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal

from rocketgram._core import parse_diameter, parse_length, parse_mass

__all__ = ["UNIT_SYSTEMS", "Units", "units"]

UnitSystemName = Literal["metric", "imperial"]

#: The unit systems, as the command line's ``--units`` names them.
UNIT_SYSTEMS: tuple[UnitSystemName, ...] = ("metric", "imperial")


@dataclass(frozen=True)
class Units:
    """How one unit system shows heights, masses and diameters: each ``(factor, symbol)``
    with ``shown = si * factor``."""

    name: UnitSystemName
    #: Heights and lengths: m or ft.
    height: tuple[float, str]
    #: Rocket (liftoff) masses: kg or lb.
    mass: tuple[float, str]
    #: Motor and small masses: g or oz.
    small_mass: tuple[float, str]
    #: Diameters: mm or in.
    diameter: tuple[float, str]

    @property
    def imperial(self) -> bool:
        return self.name == "imperial"

    def h(self, m: float) -> float:
        """A height, m, in this system's unit."""
        return m * self.height[0]

    def height_text(self, m: float) -> str:
        """A height with its unit, to the unit (``"1234 m"``, ``"4049 ft"``)."""
        return f"{self.h(m):.0f} {self.height[1]}"

    def level_text(self, m: float) -> str:
        """The label of an apogee level line at ``m`` metres: the round metric value as is,
        the converted value to the foot in imperial (``304.8`` m is ``"1000 ft"``)."""
        v = self.h(m)
        return f"{v:g} {self.height[1]}" if not self.imperial else f"{v:.0f} {self.height[1]}"

    def mass_text(self, kg: float) -> str:
        """A rocket mass to three digits (one decimal from 10 up): ``"2.34 kg"``,
        ``"5.16 lb"``, ``"12.4 lb"``."""
        v = kg * self.mass[0]
        return f"{v:.3g} {self.mass[1]}" if v < 10 else f"{v:.1f} {self.mass[1]}"

    def small_mass_text(self, kg: float) -> str:
        """A motor mass: below 1 kg in g, else in kg (metric); in oz below 1 lb, else in lb
        (imperial)."""
        if self.imperial:
            lb = kg * self.mass[0]
            return f"{kg * self.small_mass[0]:.1f} oz" if lb < 1.0 else f"{lb:.2f} lb"
        return f"{kg * 1e3:.0f} g" if kg < 1.0 else f"{kg:.3f} kg"

    def diameter_text(self, m: float) -> str:
        """A diameter: ``"38 mm"``, ``"1.50 in"``."""
        v = m * self.diameter[0]
        return f"{v:.2f} {self.diameter[1]}" if self.imperial else f"{v:.0f} {self.diameter[1]}"


@functools.lru_cache(maxsize=2)
def units(name: str = "metric") -> Units:
    """The unit system ``"metric"`` or ``"imperial"``.

    Raises
    ------
    ValueError
        Any other name (the message lists the allowed ones).
    """
    if name == "metric":
        return Units("metric", (1.0, "m"), (1.0, "kg"), (1e3, "g"), (1e3, "mm"))
    if name == "imperial":
        return Units(
            "imperial",
            (1.0 / parse_length("1 ft"), "ft"),
            (1.0 / parse_mass("1 lb"), "lb"),
            (1.0 / parse_mass("1 oz"), "oz"),
            (1.0 / parse_diameter("1 in"), "in"),
        )
    raise ValueError(f"units = {name!r}: use one of {', '.join(map(repr, UNIT_SYSTEMS))}")
