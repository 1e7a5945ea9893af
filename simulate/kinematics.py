"""Characteristic defect frequencies of a rolling-element bearing (rigid, no slip)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from ..errors import InputError
from .geometry import BearingGeometry

MAX_RPM = 1_000_000
"""Fastest shaft speed accepted, rpm (dental-turbine and spindle bearings reach about 500000)."""


@dataclass(frozen=True)
class FaultOrders:
    """Characteristic frequencies in orders (multiples of the shaft frequency).

    Attributes: ``ftf`` cage (fundamental train), ``bpfo`` ball pass outer race, ``bpfi`` ball
    pass inner race, ``bsf`` ball spin; ``two_bsf`` is the ball-defect impact rate.
    """

    ftf: float
    bpfo: float
    bpfi: float
    bsf: float

    @property
    def two_bsf(self) -> float:
        return 2.0 * self.bsf

    def in_hz(self, shaft_hz: float) -> dict[str, float]:
        """The frequencies in Hz at shaft frequency ``shaft_hz`` (Hz), with ``shaft`` itself."""
        out = {"shaft": shaft_hz}
        out.update({name: order * shaft_hz for name, order in asdict(self).items()})
        out["two_bsf"] = self.two_bsf * shaft_hz
        return out


def fault_orders(geometry: BearingGeometry) -> FaultOrders:
    """Characteristic orders of ``geometry``, with ``r = (d / D) cos(alpha)``.

    Notes
    -----
    ``FTF = (1 - r) / 2``, ``BPFO = Z (1 - r) / 2``, ``BPFI = Z (1 + r) / 2``,
    ``BSF = D / (2 d) (1 - r^2)``, all per shaft revolution.
    """
    r = geometry.diameter_ratio
    z = geometry.n_balls
    bsf = geometry.pitch_diameter_m / (2 * geometry.ball_diameter_m) * (1 - r * r)
    return FaultOrders(ftf=cage_order(r), bpfo=z * cage_order(r), bpfi=z * (1 + r) / 2, bsf=bsf)


def cage_order(diameter_ratio):
    """The cage's speed in shaft orders, ``FTF = (1 - r) / 2``, for ``r = (d / D) cos(alpha)``
    (:attr:`~ballpass.simulate.geometry.BearingGeometry.diameter_ratio`; a float or an array)."""
    return (1 - diameter_ratio) / 2


def fault_frequencies(geometry: BearingGeometry, shaft_hz: float) -> dict[str, float]:
    """Characteristic frequencies in Hz at shaft frequency ``shaft_hz`` (Hz, not rpm): shaft,
    ftf, bpfo, bpfi, bsf, two_bsf."""
    if not 0 < shaft_hz <= MAX_RPM / 60.0:
        raise InputError(f"shaft frequency {shaft_hz!r} Hz is not a speed (0 < Hz <= {MAX_RPM / 60:.0f}); "
                         "give it in Hz, rpm / 60")
    return fault_orders(geometry).in_hz(shaft_hz)
