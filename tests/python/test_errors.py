"""Each Rust error arrives as its documented Python exception (never a PanicException)."""

from __future__ import annotations

from pathlib import Path

import pytest

import rocketgram
from rocketgram import exceptions as exc


def test_hierarchy() -> None:
    assert issubclass(exc.InvalidValueError, (exc.RocketgramError, ValueError))
    assert issubclass(exc.InvalidValueError, ValueError)
    assert issubclass(exc.MissingFileError, FileNotFoundError)
    assert issubclass(exc.MissingFileError, exc.FileAccessError)
    assert issubclass(exc.FileAccessError, OSError)
    assert issubclass(exc.MotorLookupError, LookupError)
    for cls in (
        exc.CatalogError,
        exc.IntegrationError,
        exc.DownloadError,
        exc.MotorLookupError,
        exc.ResultsFileError,
    ):
        assert issubclass(cls, exc.RocketgramError)
    assert exc.RocketgramError.__module__ == "rocketgram.exceptions"


def test_invalid_value(j350w: rocketgram.Motor) -> None:
    with pytest.raises(exc.InvalidValueError, match="mass") as info:
        rocketgram.flight(j350w, mass=0.1, k=0.01)  # below the loaded motor mass
    assert isinstance(info.value, ValueError)
    assert info.value.parameter == "mass"
    with pytest.raises(ValueError, match="model"):
        rocketgram.flight(j350w, mass=4.5, k=0.01, model="rk45")  # type: ignore[arg-type]
    with pytest.raises(exc.InvalidValueError, match="cd"):
        rocketgram.flight(j350w, mass=4.5, diameter=0.1)
    with pytest.raises(exc.InvalidValueError):
        rocketgram.surface(j350w, grid=1)
    with pytest.raises(exc.InvalidValueError):
        rocketgram.nomogram(j350w, grid=8, delay_tolerance=-1.0)


def test_missing_file(tmp_path: Path) -> None:
    missing = tmp_path / "nothing.eng"
    with pytest.raises(FileNotFoundError) as info:
        rocketgram.read_motor_file(missing)
    assert isinstance(info.value, exc.MissingFileError)
    assert info.value.filename == str(missing)
    with pytest.raises(exc.MissingFileError):
        rocketgram.Catalog.open(tmp_path / "no-such-folder")


def test_file_access(tmp_path: Path) -> None:
    folder = tmp_path / "folder.eng"
    folder.mkdir()
    with pytest.raises(exc.FileAccessError) as info:
        rocketgram.read_motor_file(folder)  # a directory cannot be read as a file
    assert isinstance(info.value, OSError)
    assert not isinstance(info.value, FileNotFoundError)


def test_catalog_error_names_path_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.eng"
    bad.write_text(
        "; hand-written, broken on line 4\n"
        "J350W 38 356 6-10-14 0.3735 0.7264 AT\n"
        "0.1 300.0\n"
        "0.2 three-hundred\n"
        "1.5 0.0\n"
    )
    with pytest.raises(exc.CatalogError) as info:
        rocketgram.read_motor_file(bad)
    assert info.value.path == str(bad)
    assert info.value.line == 4
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(exc.CatalogError):
        rocketgram.Catalog.open(empty)


def test_motor_lookup(catalog: rocketgram.Catalog) -> None:
    with pytest.raises(LookupError, match="ZZ9999"):
        catalog.find("ZZ9999")
    with pytest.raises(exc.MotorLookupError):
        catalog.motors(manufacturer="No Such Rocket Works")
    with pytest.raises(exc.InvalidValueError):
        catalog.motors(impulse_class="J7")


def test_integration_error(j350w: rocketgram.Motor) -> None:
    # A drag so large that the fixed-step integration cannot follow it.
    with pytest.raises(exc.IntegrationError):
        rocketgram.flight(j350w, mass=0.7, k=100.0, model="curve")


def test_download_error(tmp_path: Path) -> None:
    # Nothing listens on port 9 of the loopback: the connection is refused at once.
    with pytest.raises(exc.DownloadError) as info:
        rocketgram.Catalog.fetch("AeroTech", tmp_path, api_url="http://127.0.0.1:9/api/v1")
    assert info.value.url is not None and info.value.url.startswith("http://127.0.0.1:9")
