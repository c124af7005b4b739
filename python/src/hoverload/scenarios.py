"""Scenarios of SPEC section 4 as data.

A :class:`Scenario` holds everything a master needs: the duration, the piecewise-constant altitude
reference (``vz_ref = az_ref = 0``), the ``QuadrotorPlant`` parameters and the
``AltitudeController`` parameters (by their FMI names).  The control law is chosen separately
(:data:`LAWS`), since every scenario runs for both laws.

Only scenarios the vertical Python plant can fly are here (E1 needs motor lag and sensor noise).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

__all__ = ["LAWS", "Scenario", "SCENARIOS", "S1A", "S1B", "S1P", "S2", "S3", "law_value", "law_name"]

LAWS: Mapping[str, int] = {"lrsmc": 1, "stsmc": 2}
"""The ``law`` enumeration of the controller FMU: name -> value."""

ParamValue = float | int | bool


def law_value(law: str | int) -> int:
    """The enumeration value of a law given by name (``"lrsmc"``) or value (``1``)."""
    if isinstance(law, str):
        try:
            return LAWS[law]
        except KeyError:
            raise ValueError(f"unknown law {law!r}; expected one of {', '.join(LAWS)}") from None
    if law not in LAWS.values():
        raise ValueError(f"unknown law value {law!r}")
    return int(law)


def law_name(law: str | int) -> str:
    """The enumeration name of a law given by name or value."""
    value = law_value(law)
    return next(name for name, v in LAWS.items() if v == value)


@dataclass(frozen=True)
class Scenario:
    """One scenario of SPEC section 4."""

    id: str
    """Identifier as in SPEC section 4 (``"S1a"``, ``"S2"``...)."""
    description: str
    """What the scenario does, one line."""
    duration: float
    """Simulated time [s], from t = 0."""
    z_ref_steps: tuple[tuple[float, float], ...]
    """Piecewise-constant reference: ``(t_from, z_ref)`` pairs, sorted, the first at t = 0."""
    plant: Mapping[str, ParamValue] = field(default_factory=dict)
    """``QuadrotorPlant`` parameters that differ from their defaults."""
    controller: Mapping[str, ParamValue] = field(default_factory=dict)
    """``AltitudeController`` parameters (other than ``law``) that differ from their defaults."""

    def z_ref(self, t: float) -> float:
        """The altitude reference at time ``t`` [m]."""
        value = self.z_ref_steps[0][1]
        for t_from, z in self.z_ref_steps:
            if t >= t_from:
                value = z
            else:
                break
        return value

    def load_events(self) -> list[tuple[float, float]]:
        """Payload events ``(time, delta_kg)`` with non-zero delta, sorted by time."""
        events = []
        for i in range(1, 5):
            dm = float(self.plant.get(f"load_delta_{i}", 0.0))
            if dm != 0.0:
                events.append((float(self.plant.get(f"load_time_{i}", 0.0)), dm))
        return sorted(events)

    def windows(self) -> list[tuple[float, float]]:
        """Analysis windows ``[start, end)``: split at reference changes and load events."""
        cuts = {0.0, self.duration}
        cuts.update(t for t, _ in self.z_ref_steps if 0.0 < t < self.duration)
        cuts.update(t for t, _ in self.load_events() if 0.0 < t < self.duration)
        ordered = sorted(cuts)
        return list(zip(ordered[:-1], ordered[1:]))

    def controller_parameters(self, law: str | int) -> dict[str, ParamValue]:
        """Controller parameters for one law, ``law`` included."""
        params: dict[str, ParamValue] = {"law": law_value(law)}
        params.update(self.controller)
        return params


S1A = Scenario(
    id="S1a",
    description="rest at z=0, z_ref = 5 m from t=0",
    duration=20.0,
    z_ref_steps=((0.0, 5.0),),
    plant={"z_start": 0.0, "vz_start": 0.0, "ground": True},
)

S1B = Scenario(
    id="S1b",
    description="rest at z=0, z_ref = 8 m (0-25 s), 5 m (25-50 s), 8 m (50-70 s)",
    duration=70.0,
    z_ref_steps=((0.0, 8.0), (25.0, 5.0), (50.0, 8.0)),
    plant={"z_start": 0.0, "vz_start": 0.0, "ground": True},
)

S2 = Scenario(
    id="S2",
    description="exact hover at 5 m; +1 kg at 20 s, -0.5 kg at 40 s",
    duration=60.0,
    z_ref_steps=((0.0, 5.0),),
    plant={
        "z_start": 5.0,
        "vz_start": 0.0,
        "m_start": 2.0,
        "load_time_1": 20.0,
        "load_delta_1": 1.0,
        "load_time_2": 40.0,
        "load_delta_2": -0.5,
    },
    controller={"m_hat_start": 2.0},
)

S3 = Scenario(
    id="S3",
    description="exact hover at 5 m, d(t) = 3 sin(t) N",
    duration=60.0,
    z_ref_steps=((0.0, 5.0),),
    plant={"z_start": 5.0, "vz_start": 0.0, "d_amplitude": 3.0, "d_omega": 1.0},
)

S1P = Scenario(
    id="S1p",
    description="the paper as printed (adaptation=always): rest at z=0, z_ref = 0.5 m",
    duration=20.0,
    z_ref_steps=((0.0, 0.5),),
    plant={"z_start": 0.0, "vz_start": 0.0, "ground": True},
    controller={"adaptation": 2},
)

SCENARIOS: Mapping[str, Scenario] = {s.id: s for s in (S1A, S1B, S2, S3, S1P)}
"""All scenarios by id."""
