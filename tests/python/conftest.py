"""Fixtures: the real ThrustCurve.org catalogue and matplotlib's Agg backend."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import rocketgram

REPO = Path(__file__).resolve().parents[2]


def catalog_dir() -> Path:
    """``$ROCKETGRAM_CATALOG``, else ``../shared/catalog/thrustcurve.org`` beside the repo."""
    env = os.environ.get("ROCKETGRAM_CATALOG")
    path = Path(env) if env else REPO.parent / "shared" / "catalog" / "thrustcurve.org"
    if not path.is_dir():
        pytest.fail(f"no catalogue at {path}; set ROCKETGRAM_CATALOG")
    return path


@pytest.fixture(scope="session")
def catalog() -> rocketgram.Catalog:
    return rocketgram.Catalog.open(catalog_dir())


@pytest.fixture(scope="session")
def j350w(catalog: rocketgram.Catalog) -> rocketgram.Motor:
    return catalog.find("J350W", manufacturer="AeroTech")


@pytest.fixture(autouse=True, scope="session")
def agg_backend() -> None:
    import matplotlib

    matplotlib.use("Agg")
