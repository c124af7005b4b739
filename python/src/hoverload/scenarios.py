"""Scenarios of SPEC section 4 as data.

A :class:`Scenario` holds everything a master needs: the duration, the piecewise-constant altitude
reference (``vz_ref = az_ref = 0``), the ``QuadrotorPlant`` parameters and the
``AltitudeController`` parameters (by their FMI names, SPEC section 3), the sensor noise the master
adds to the controller's measurements, the communication steps the report flies and the analysis
windows of SPEC section 5.  The control law is chosen separately (:data:`LAWS`), since every scenario
runs for both laws.  Nothing here is code: a scenario differs from another only by its data.

Which scenarios are flown at 10 ms as well as 1 ms (``steps``), and why: the sample rate matters
wherever the discrete controller meets fast dynamics or a discontinuity, i.e. where SPEC section 5
measures something the sampling changes:

- ``S1a`` (tracking): the learning-rate surface and the reaching law act hardest at the start of a
  large step, where a 10x coarser sample and hold changes the transient the paper's claim 1 times;
- ``S2`` (load changes): recovery, peak errors and above all the thrust ripple of claim 4, which for
  the super-twisting law's discontinuous ``sign(s)`` scales with the sample period;
- ``S3`` (d = 3 sin t): disturbance rejection of claim 7 depends on how fast the laws react;
- ``E1`` (flight test): a real autopilot samples at a few ms, with noise, motor lag and a thrust
  limit; 10 ms is the pessimistic end.

``E2`` (ten minutes of hover under RTK noise, SPEC v2) measures the slow drift of the estimator: at
1 ms (SPEC's figures; 600,000 steps per run, about 6 s each) and at 10 ms, where the same noise
makes the estimates' band three times wider and the command regressor's drift faster (cheap: 60,000
steps). Its CSVs keep every 100th row.

Companions: ``S2`` and ``E1`` are also flown with the v1 estimator (:data:`V1_ESTIMATOR`, both
laws), ``E2`` with eq. 26's regressor (LR-SMC), so the report can set v1 beside v2's defaults;
``E1`` and ``E2`` (the scenarios with sensor noise) with ``observer=off`` (:data:`OBSERVER_OFF`, both
laws: the v2 law on the raw measurements, SPEC 2.i), so the report can set v2's thrust beside v3's.

``S1b`` is three more steps of the ``S1a`` kind (its 10 ms run would repeat ``S1a``'s lesson at
3.5x the cost), and ``S1p`` shows a structural property of the printed estimator (eq. 26 integrated
outside the boundary layer), which diverges at any sample rate; they are flown at 1 ms only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

__all__ = [
    "LAWS",
    "Companion",
    "Scenario",
    "SensorNoise",
    "SCENARIOS",
    "S1A",
    "S1B",
    "S1P",
    "S2",
    "S3",
    "E1",
    "E2",
    "V1_ESTIMATOR",
    "OBSERVERS",
    "OBSERVER_OFF",
    "OBSERVER_OFF_COMPANION",
    "law_value",
    "law_name",
    "observer_name",
    "get_scenario",
]

LAWS: Mapping[str, int] = {"lrsmc": 1, "stsmc": 2}
"""The ``law`` enumeration of the controller FMU: name -> value."""

LAW_LABELS: Mapping[str, str] = {"lrsmc": "proposed (LR-SMC)", "stsmc": "super-twisting (ST-SMC)"}
"""Human-readable names of the laws, for tables and plots."""

ParamValue = float | int | bool

OBSERVERS: Mapping[str, int] = {"kalman": 1, "off": 2}
"""The ``observer`` enumeration of the controller FMU (SPEC 2.i, v3): name -> value."""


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


def observer_name(controller: Mapping[str, ParamValue]) -> str:
    """The ``observer`` setting of these controller parameters by name (absent: SPEC v3's default)."""
    value = controller.get("observer", OBSERVERS["kalman"])
    return next((name for name, v in OBSERVERS.items() if v == value), str(value))


def law_name(law: str | int) -> str:
    """The enumeration name of a law given by name or value."""
    value = law_value(law)
    return next(name for name, v in LAWS.items() if v == value)


@dataclass(frozen=True)
class SensorNoise:
    """White Gaussian noise the master adds to the controller's ``z`` and ``vz`` inputs.

    One sample per communication step, drawn from ``numpy.random.default_rng(seed)``: first the
    ``n`` altitude samples, then the ``n`` velocity samples (``n`` = number of steps).  Both laws see
    the same realisation; the seed is recorded with every run.
    """

    sigma_z: float
    """Standard deviation of the altitude noise [m]."""
    sigma_vz: float
    """Standard deviation of the vertical velocity noise [m/s]."""
    seed: int
    """Seed of the numpy Generator."""


@dataclass(frozen=True)
class Companion:
    """An extra run flown beside a scenario with some controller parameters changed."""

    name: str
    """Short name (used in file names and legends)."""
    controller: Mapping[str, ParamValue]
    """Controller parameters that replace the scenario's."""
    laws: tuple[str, ...] = ("lrsmc",)
    """The laws the companion is flown with (parameters a law ignores make no companion for it)."""
    description: str = ""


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
    noise: SensorNoise | None = None
    """Measurement noise added by the master to the controller's ``z`` and ``vz`` (None: exact)."""
    steps: tuple[float, ...] = (1e-3,)
    """Communication steps the report flies it with [s] (see the module docstring for the choice)."""
    error_window: tuple[float, float] | None = None
    """Window of the rms and max of e (SPEC section 5, S3: 10-60 s); None: not computed."""
    companions: tuple[Companion, ...] = ()
    """Extra runs flown beside it (S1p: the same run with the boundary-layer gating)."""
    drift_times: tuple[float, ...] = ()
    """Times at which the report gives m_hat and d_hat [s] (E2's estimator drift); the drift
    window of max |m_hat - m| and max |d_hat| is ``error_window``."""
    csv_stride: int = 1
    """Every how many rows the per-run CSV keeps (1: all; E2's 600,000 rows are thinned)."""
    thrust_zoom: tuple[float, float] | None = None
    """``[start, end)`` [s] of the short window the report's thrust figure shows sample by sample (the
    thrust of a whole noisy flight is a solid band at any figure size); None: no thrust figure."""

    def z_ref(self, t: float) -> float:
        """The altitude reference at time ``t`` [m]."""
        value = self.z_ref_steps[0][1]
        for t_from, z in self.z_ref_steps:
            if t >= t_from - 1e-9 * max(1.0, abs(t_from)):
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

    def reference_steps(self) -> list[tuple[float, float, float]]:
        """Every change of the reference ``(time, z_from, z_to)``, the first from ``z_start``."""
        out = []
        previous = float(self.plant.get("z_start", 0.0))
        for t_from, z in self.z_ref_steps:
            if z != previous:
                out.append((float(t_from), previous, float(z)))
            previous = z
        return out

    def windows(self) -> list[tuple[float, float]]:
        """Analysis windows ``[start, end)``: split at reference changes and load events."""
        cuts = {0.0, self.duration}
        cuts.update(t for t, _ in self.z_ref_steps if 0.0 < t < self.duration)
        cuts.update(t for t, _ in self.load_events() if 0.0 < t < self.duration)
        ordered = sorted(cuts)
        return list(zip(ordered[:-1], ordered[1:]))

    def window_end(self, start: float) -> float:
        """End of the analysis window that starts at ``start``."""
        for w0, w1 in self.windows():
            if abs(w0 - start) <= 1e-9 * max(1.0, abs(start)):
                return w1
        raise ValueError(f"no analysis window of {self.id} starts at {start}")

    def controller_parameters(self, law: str | int) -> dict[str, ParamValue]:
        """Controller parameters for one law, ``law`` included."""
        params: dict[str, ParamValue] = {"law": law_value(law)}
        params.update(self.controller)
        return params


V1_ESTIMATOR: Mapping[str, ParamValue] = {"anti_windup": 2, "regressor": 2}
"""The v1 estimator (SPEC v1): no anti-windup (``anti_windup=off``) and eq. 26's regressor
``u_hat_1z`` (``regressor=command``); v2's defaults are ``freeze`` and ``desired`` (SPEC 2.g, 2.h)."""

V1_COMPANION = Companion(
    name="v1",
    controller=V1_ESTIMATOR,
    laws=("lrsmc", "stsmc"),
    description="the v1 estimator (anti_windup=off, regressor=command; the super-twisting law has no "
    "regressor, only its integral's anti-windup changes)",
)

OBSERVER_OFF: Mapping[str, ParamValue] = {"observer": OBSERVERS["off"]}
"""The v2 front end (SPEC 2.i): the law on the raw measurements, no observer."""

OBSERVER_OFF_COMPANION = Companion(
    name="observer_off",
    controller=OBSERVER_OFF,
    laws=("lrsmc", "stsmc"),
    description="observer=off: the v2 law on the raw noisy z and vz (SPEC 2.i), beside v3's Kalman filter",
)

S1A = Scenario(
    id="S1a",
    description="rest at z=0, z_ref = 5 m from t=0",
    duration=20.0,
    z_ref_steps=((0.0, 5.0),),
    plant={"z_start": 0.0, "vz_start": 0.0, "ground": True},
    steps=(1e-3, 1e-2),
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
    steps=(1e-3, 1e-2),
    companions=(V1_COMPANION,),
)

S3 = Scenario(
    id="S3",
    description="exact hover at 5 m, d(t) = 3 sin(t) N",
    duration=60.0,
    z_ref_steps=((0.0, 5.0),),
    plant={"z_start": 5.0, "vz_start": 0.0, "d_amplitude": 3.0, "d_omega": 1.0},
    steps=(1e-3, 1e-2),
    error_window=(10.0, 60.0),
)

S1P = Scenario(
    id="S1p",
    description="the paper as printed (adaptation=always): rest at z=0, z_ref = 0.5 m",
    duration=20.0,
    z_ref_steps=((0.0, 0.5),),
    plant={"z_start": 0.0, "vz_start": 0.0, "ground": True},
    controller={"adaptation": 2},
    companions=(
        Companion(
            name="boundary_layer",
            controller={"adaptation": 1},
            laws=("lrsmc",),
            description="the same run with the default boundary-layer gating of eq. 26 (SPEC 2.e)",
        ),
    ),
)

E1_VEHICLE_MASS = 1.3
"""E1: mass of the paper's vehicle [kg]; the controller is told this and nothing of the load."""
E1_TAKEOFF_LOAD = 0.5
"""E1: take-off load the controller is not told of [kg]."""
E1_THRUST_LIMIT = 28.8
"""E1: lift limit [N]; the 1 kg load is 9.8/28.8 = 34 % of it, as the paper states."""

E1 = Scenario(
    id="E1",
    description=(
        "flight test: 1.3 kg vehicle + 0.5 kg untold take-off load, climb from rest to 5 m, "
        "+1 kg at 10 s, all 1.5 kg released at 30 s; 28.8 N thrust limit, 20 ms motor lag, RTK noise"
    ),
    duration=45.0,
    z_ref_steps=((0.0, 5.0),),
    plant={
        "m_start": E1_VEHICLE_MASS + E1_TAKEOFF_LOAD,
        "z_start": 0.0,
        "vz_start": 0.0,
        "ground": True,
        "load_time_1": 10.0,
        "load_delta_1": 1.0,
        "load_time_2": 30.0,
        "load_delta_2": -(1.0 + E1_TAKEOFF_LOAD),
        "thrust_max": E1_THRUST_LIMIT,
        "motor_tau": 0.02,
    },
    controller={
        "m_hat_start": E1_VEHICLE_MASS,
        "m_nominal": E1_VEHICLE_MASS,
        "thrust_max": E1_THRUST_LIMIT,
    },
    noise=SensorNoise(sigma_z=0.01, sigma_vz=0.02, seed=20_200_817),
    steps=(1e-3, 1e-2),
    companions=(V1_COMPANION, OBSERVER_OFF_COMPANION),
    thrust_zoom=(25.0, 25.3),
)

E2_MASS = E1_VEHICLE_MASS + 1.0 + E1_TAKEOFF_LOAD
"""E2: E1's vehicle carrying its 1 kg load (and the take-off load), 2.8 kg [kg]."""
E2_BELIEF = 2.0
"""E2: the mass the controller is told [kg] (m_hat_start; the super-twisting law's m_nominal)."""
E2_THRUST_LIMIT = 56.0
"""E2: thrust limit in plant and controller [N], twice the hover thrust (2.8 kg x 9.8 = 27.4 N)."""
E2_DRIFT_TIMES = (60.0, 300.0, 600.0)
"""E2: the times at which the report gives m_hat and d_hat [s] (SPEC 4)."""

E2 = Scenario(
    id="E2",
    description=(
        "long flight: E1's vehicle with its 1 kg load (2.8 kg) hovers at 5 m for 600 s, the controller "
        "told 2.0 kg; 56 N thrust limit, 20 ms motor lag, RTK noise: estimator drift"
    ),
    duration=600.0,
    z_ref_steps=((0.0, 5.0),),
    plant={
        "m_start": E2_MASS,
        "z_start": 5.0,
        "vz_start": 0.0,
        "thrust_max": E2_THRUST_LIMIT,
        "motor_tau": 0.02,
    },
    controller={
        "m_hat_start": E2_BELIEF,
        "m_nominal": E2_BELIEF,
        "thrust_max": E2_THRUST_LIMIT,
    },
    noise=SensorNoise(sigma_z=0.01, sigma_vz=0.02, seed=20_261_215),
    steps=(1e-3, 1e-2),
    error_window=(60.0, 600.0),
    drift_times=E2_DRIFT_TIMES,
    csv_stride=100,
    companions=(
        Companion(
            name="command",
            controller={"regressor": 2},
            laws=("lrsmc",),
            description="eq. 26's regressor u_hat_1z (regressor=command, as v1 and the paper)",
        ),
        OBSERVER_OFF_COMPANION,
    ),
    thrust_zoom=(300.0, 300.3),
)

SCENARIOS: Mapping[str, Scenario] = {s.id: s for s in (S1A, S1B, S2, S3, S1P, E1, E2)}
"""All scenarios by id, in the order of SPEC section 4."""


def get_scenario(name: str) -> Scenario:
    """The scenario of that id (case-insensitive); ``KeyError`` with the known ids otherwise."""
    for sid, sc in SCENARIOS.items():
        if sid.lower() == name.lower():
            return sc
    raise KeyError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
