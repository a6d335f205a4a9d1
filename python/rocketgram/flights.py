"""Many rockets on one motor in one call: :func:`flights`, vectorised over numpy arrays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rocketgram import _core

__all__ = ["Flights", "flights"]


@dataclass(frozen=True)
class Flights:
    """The apexes of many rockets, each field an array of the broadcast shape of the inputs.

    Every value equals :func:`rocketgram.flight` of the same rocket, bit for bit (the fields
    have that function's names and units: SI, ``K`` in kg/m at the site).
    """

    #: Liftoff time (thrust first exceeds weight), s.
    t_0: NDArray[np.float64]
    #: Burnout time, s.
    t_b: NDArray[np.float64]
    #: Height at burnout above the site, m.
    h_b: NDArray[np.float64]
    #: Velocity at burnout, m/s.
    v_b: NDArray[np.float64]
    #: Time to apogee ``t_S``, s.
    t_s: NDArray[np.float64]
    #: Apogee ``h_S`` above the site, m.
    h_s: NDArray[np.float64]
    #: Ideal ejection delay ``t_S - t_B``, s (0 where there is no apex).
    ideal_delay_s: NDArray[np.float64]
    #: Largest velocity, m/s.
    max_velocity_m_s: NDArray[np.float64]
    #: Largest Mach number.
    max_mach: NDArray[np.float64]
    #: Liftoff thrust-to-weight.
    thrust_to_weight: NDArray[np.float64]
    #: The drag parameter ``K`` at the site, kg/m (as given, or from diameter and cd).
    k: NDArray[np.float64]
    #: ``"apex"``, ``"no_liftoff"`` or ``"sinks_before_burnout"`` per rocket.
    status: NDArray[np.str_]


def _invalid(parameter: str, message: str) -> _core.InvalidValueError:
    error = _core.InvalidValueError(message)
    error.parameter = parameter
    return error


def _flat(name: str, value: ArrayLike | None, shape: tuple[int, ...]) -> NDArray[np.float64] | None:
    if value is None:
        return None
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise _invalid(name, f"{name}: not numbers ({e})") from None
    return np.ascontiguousarray(np.broadcast_to(array, shape).ravel())


def flights(
    motor: _core.Motor,
    *,
    mass: ArrayLike,
    k: ArrayLike | None = None,
    diameter: ArrayLike | None = None,
    cd: ArrayLike | None = None,
    **settings: Any,
) -> Flights:
    """Apogee, time to apogee and the rest of :func:`rocketgram.flight` for many rockets on
    one motor, vectorised: ``mass`` and ``k`` (or ``diameter`` and ``cd``) are numbers or
    arrays that broadcast together (numpy's rules), e.g. a mass column against a ``K`` row
    for a grid, or matched arrays of Monte Carlo samples.

    The rockets are flown in parallel on every core with the GIL released, in lockstep lanes
    of four neighbouring masses; Ctrl-C raises ``KeyboardInterrupt`` within a few milliseconds.
    The keyword ``settings`` are those of :func:`rocketgram.flight` (``site_altitude``,
    ``model``, ``gravity``, ``steps``...). At most ``rocketgram.MAX_FLIGHTS`` rockets per
    call.

    Raises
    ------
    InvalidValueError
        Arrays that do not broadcast, a drag given both ways or half, a value out of range
        (the message names it; on Python 3.11+ a note gives its index in the broadcast
        arrays).
    IntegrationError
        A flight that cannot be integrated.

    Examples
    --------
    >>> m = np.linspace(2.0, 6.0, 50)[:, None]                    # doctest: +SKIP
    >>> k = np.geomspace(1e-4, 1e-2, 40)[None, :]                 # doctest: +SKIP
    >>> grid = rocketgram.flights(j350, mass=m, k=k)              # doctest: +SKIP
    >>> grid.h_s.shape                                            # doctest: +SKIP
    (50, 40)
    """
    given = {"mass": mass, "k": k, "diameter": diameter, "cd": cd}
    try:
        shape = np.broadcast_shapes(*(np.shape(v) for v in given.values() if v is not None))
    except ValueError as e:
        shapes = ", ".join(f"{n} {np.shape(v)}" for n, v in given.items() if v is not None)
        raise _invalid("mass", f"the arrays do not broadcast together: {shapes}") from e
    masses = _flat("mass", mass, shape)
    assert masses is not None
    out = _core.flights(
        motor,
        masses,
        _flat("k", k, shape),
        _flat("diameter", diameter, shape),
        _flat("cd", cd, shape),
        **settings,
    )
    names = np.asarray(out.pop("status_names"))
    status = names[np.asarray(out.pop("status"))].reshape(shape)
    return Flights(status=status, **{n: np.asarray(a).reshape(shape) for n, a in out.items()})
