"""rocketgram: apogee and time to apogee of model and high-power rockets, and nomograms.

The numerics are Rust (``rocketgram._core``); this package re-exports them and adds
matplotlib plots (:mod:`rocketgram.plot`, install the ``plot`` extra). SI units throughout:
kg, m, s, N, and ``K = rho A Cd`` in kg/m.

Examples
--------
>>> import rocketgram
>>> cat = rocketgram.Catalog.open("catalog/")                      # doctest: +SKIP
>>> j350 = cat.find("J350W")                                        # doctest: +SKIP
>>> r = rocketgram.flight(j350, mass=4.5, diameter=0.12, cd=0.75)   # doctest: +SKIP
>>> c = rocketgram.calibrate(cat.find("H128W"), mass=1.45, apogee="640m", diameter="54mm")  # doctest: +SKIP
>>> nomo = rocketgram.nomogram(j350)                                # doctest: +SKIP
>>> results = rocketgram.open_results("aerotech.mcap")              # doctest: +SKIP
>>> fig = rocketgram.plot.nomogram(results.find("J350W").nomogram)  # doctest: +SKIP
"""

from rocketgram._core import (
    DEFAULT_GRID_POINTS,
    FLAG_HIGH_MACH,
    FLAG_LOW_THRUST_TO_WEIGHT,
    FLAG_NO_LIFTOFF,
    MAX_FLIGHTS,
    BatchReport,
    BestMass,
    Calibration,
    Catalog,
    CdMargin,
    CeilingLimits,
    DelayLine,
    DragTable,
    Failure,
    FetchReport,
    FlightResult,
    GuideEntry,
    GuideResult,
    LevelLine,
    LinePiece,
    Motor,
    MotorCurve,
    Nomogram,
    NomogramRecord,
    Results,
    Rocket,
    SafeMass,
    Surfaces,
    Trajectory,
    __version__,
    calibrate,
    flight,
    guide,
    limits,
    nomogram,
    open_results,
    parse_diameter,
    parse_length,
    parse_mass,
    read_drag_table,
    read_motor_file,
    standard_density,
    surface,
    write_nomograms,
)
from rocketgram.exceptions import (
    CatalogError,
    DownloadError,
    FileAccessError,
    IntegrationError,
    InvalidValueError,
    MissingFileError,
    MotorLookupError,
    ResultsFileError,
    RocketgramError,
)
from rocketgram.flights import Flights, flights

__all__ = [
    "DEFAULT_GRID_POINTS",
    "FLAG_HIGH_MACH",
    "FLAG_LOW_THRUST_TO_WEIGHT",
    "FLAG_NO_LIFTOFF",
    "MAX_FLIGHTS",
    "BatchReport",
    "BestMass",
    "Calibration",
    "Catalog",
    "CatalogError",
    "CdMargin",
    "CeilingLimits",
    "DelayLine",
    "DownloadError",
    "DragTable",
    "Failure",
    "FetchReport",
    "FileAccessError",
    "FlightResult",
    "Flights",
    "GuideEntry",
    "GuideResult",
    "IntegrationError",
    "InvalidValueError",
    "LevelLine",
    "LinePiece",
    "MissingFileError",
    "Motor",
    "MotorCurve",
    "MotorLookupError",
    "Nomogram",
    "NomogramRecord",
    "Results",
    "ResultsFileError",
    "Rocket",
    "RocketgramError",
    "SafeMass",
    "Surfaces",
    "Trajectory",
    "__version__",
    "calibrate",
    "flight",
    "flights",
    "guide",
    "limits",
    "nomogram",
    "open_results",
    "parse_diameter",
    "parse_length",
    "parse_mass",
    "plot",
    "read_drag_table",
    "read_motor_file",
    "standard_density",
    "surface",
    "write_nomograms",
]

# The plotting helpers import matplotlib only when called, so this stays cheap.
from rocketgram import plot
