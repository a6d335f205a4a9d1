"""The exceptions rocketgram raises.

Every error is a :class:`RocketgramError`; the classes below say what went wrong. Those that
correspond to a built-in exception also derive from it, so ``except ValueError`` and
``except FileNotFoundError`` work as usual::

    RocketgramError(Exception)
    ├── InvalidValueError(RocketgramError, ValueError)       parameter out of range, bad option
    ├── FileAccessError(RocketgramError, OSError)            a file cannot be read or written
    │   └── MissingFileError(FileAccessError, FileNotFoundError)
    ├── CatalogError(RocketgramError)                        malformed motor file (.path, .line)
    ├── ResultsFileError(RocketgramError)                    not a results file, corrupt (.path)
    ├── MotorLookupError(RocketgramError, LookupError)       no motor, or several, match a name
    ├── IntegrationError(RocketgramError)                    numerical failure
    └── DownloadError(RocketgramError)                       ThrustCurve.org download failed (.url)

The classes are defined by the compiled module (``rocketgram._core``), which maps every Rust
error to one of them in a single place.
"""

from rocketgram._core import (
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

__all__ = [
    "CatalogError",
    "DownloadError",
    "FileAccessError",
    "IntegrationError",
    "InvalidValueError",
    "MissingFileError",
    "MotorLookupError",
    "ResultsFileError",
    "RocketgramError",
]
