"""Pure-Python vertical-axis quadrotor plant (SPEC section 3, ``QuadrotorPlant``, z axis only).

The plant integrates the altitude dynamics of eq. 14 with the drag of Table 1::

    z'' = (thrust*cos(phi)*cos(theta) + d(t)) / m(t) - g - kd_z*vz / m(t)
    d(t) = d_bias + d_amplitude*sin(d_omega*t + d_phase) + d_ext
    m(t) = m_start + sum(load_delta_i for every event i with load_time_i <= t)

with classical fourth-order Runge-Kutta.  A communication step ``[t0, t1]`` is first split exactly
at the payload events that fall strictly inside it; each resulting segment is then split into the
smallest number of *equal* sub-steps no longer than ``internal_step``.  The mass is constant on a
segment (it changes exactly at the event time), and d(t) is evaluated at every RK4 stage time.

The attitude is not simulated: ``phi_start`` and ``theta_start`` are held constant (both 0 by
default), which is all a vertical-axis master needs.  The thrust is clamped to
``[0, thrust_max]``.  With ``ground`` true the vehicle rests on z = 0 (z = 0, vz = 0) whenever it
is on the ground and the net upward acceleration at rest is not positive; it never falls through.

Parameter names are those of the ``QuadrotorPlant`` FMU of SPEC section 3, so a scenario can drive
either this plant or the FMU with the same dictionary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Mapping

__all__ = ["PlantParameters", "QuadrotorPlant"]

# Two instants closer than this (relative to max(1, |t|)) are the same instant: a payload event
# computed as 20.0 and a communication point computed as 20000*0.001 must coincide.
_TIME_TOL = 1e-9


@dataclass
class PlantParameters:
    """Parameters of the vertical plant; names and defaults as SPEC section 3 ``QuadrotorPlant``."""

    m_start: float = 2.0
    """Mass at t = 0 [kg]."""
    kd_z: float = 0.010
    """Vertical linear drag coefficient [N.s/m]."""
    g: float = 9.8
    """Gravity [m/s2]."""
    z_start: float = 0.0
    """Initial altitude [m]."""
    vz_start: float = 0.0
    """Initial vertical velocity [m/s]."""
    phi_start: float = 0.0
    """Roll angle [rad], held constant (no attitude dynamics here)."""
    theta_start: float = 0.0
    """Pitch angle [rad], held constant (no attitude dynamics here)."""
    load_time_1: float = 0.0
    """Time of payload event 1 [s]."""
    load_delta_1: float = 0.0
    """Mass change of payload event 1 [kg] (0: no event)."""
    load_time_2: float = 0.0
    """Time of payload event 2 [s]."""
    load_delta_2: float = 0.0
    """Mass change of payload event 2 [kg] (0: no event)."""
    load_time_3: float = 0.0
    """Time of payload event 3 [s]."""
    load_delta_3: float = 0.0
    """Mass change of payload event 3 [kg] (0: no event)."""
    load_time_4: float = 0.0
    """Time of payload event 4 [s]."""
    load_delta_4: float = 0.0
    """Mass change of payload event 4 [kg] (0: no event)."""
    d_bias: float = 0.0
    """Constant vertical disturbance force [N]."""
    d_amplitude: float = 0.0
    """Amplitude of the sinusoidal vertical disturbance [N]."""
    d_omega: float = 0.0
    """Angular frequency of the disturbance [rad/s]."""
    d_phase: float = 0.0
    """Phase of the disturbance [rad]."""
    thrust_max: float = 1e6
    """Upper thrust limit [N]; the lower limit is 0."""
    ground: bool = True
    """True: the vehicle rests on z = 0 while the thrust cannot lift it."""
    internal_step: float = 1e-3
    """Longest RK4 sub-step [s]."""

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> PlantParameters:
        """Build from a ``{name: value}`` mapping, rejecting unknown names."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise KeyError(f"unknown QuadrotorPlant parameter(s): {', '.join(unknown)}")
        return cls(**dict(values))

    def events(self) -> list[tuple[float, float]]:
        """The payload events ``(time, delta)`` with a non-zero delta, sorted by time."""
        pairs = [
            (self.load_time_1, self.load_delta_1),
            (self.load_time_2, self.load_delta_2),
            (self.load_time_3, self.load_delta_3),
            (self.load_time_4, self.load_delta_4),
        ]
        return sorted((float(t), float(dm)) for t, dm in pairs if dm != 0.0)


class QuadrotorPlant:
    """Vertical-axis quadrotor: state ``z``, ``vz``; see the module docstring for the model.

    Typical use by a master::

        plant = QuadrotorPlant(PlantParameters(z_start=5.0))
        plant.advance(tc, tc + h, thrust)   # thrust held constant over the step
    """

    def __init__(self, parameters: PlantParameters | Mapping[str, Any] | None = None) -> None:
        if parameters is None:
            parameters = PlantParameters()
        elif not isinstance(parameters, PlantParameters):
            parameters = PlantParameters.from_mapping(parameters)
        p = parameters
        if not p.internal_step > 0.0:
            raise ValueError("internal_step must be > 0")
        if not p.m_start > 0.0:
            raise ValueError("m_start must be > 0")
        self.parameters: PlantParameters = p
        self._events = p.events()
        self._tilt = math.cos(p.phi_start) * math.cos(p.theta_start)
        self.t: float = 0.0
        """Time of the current state [s]."""
        self.z: float = float(p.z_start)
        """Altitude [m]."""
        self.vz: float = float(p.vz_start)
        """Vertical velocity [m/s]."""
        self.d_ext: float = 0.0
        """Extra vertical force [N] added to d(t) (input of the FMU of the same name)."""
        self.last_substeps: int = 0
        """Number of RK4 sub-steps taken by the last :meth:`advance` (resting sub-steps included)."""
        if p.ground and self.z < 0.0:
            self.z = 0.0
            self.vz = max(self.vz, 0.0)
        if self.mass(0.0) <= 0.0:
            raise ValueError("the payload events make the mass non-positive")
        for te, _ in self._events:
            if self.mass(te) <= 0.0:
                raise ValueError("the payload events make the mass non-positive")

    # ------------------------------------------------------------------ model functions
    def mass(self, t: float) -> float:
        """Mass at time ``t`` [kg]: events with ``load_time <= t`` have happened."""
        tol = _TIME_TOL * max(1.0, abs(t))
        m = self.parameters.m_start
        for te, dm in self._events:
            if te <= t + tol:
                m += dm
        return m

    def disturbance(self, t: float) -> float:
        """Vertical disturbance force d(t) [N], including ``d_ext``."""
        p = self.parameters
        return p.d_bias + p.d_amplitude * math.sin(p.d_omega * t + p.d_phase) + self.d_ext

    def acceleration(self, t: float, vz: float, thrust: float, mass: float | None = None) -> float:
        """z'' [m/s2] at time ``t`` for velocity ``vz`` and a thrust command (clamped here)."""
        p = self.parameters
        m = self.mass(t) if mass is None else mass
        u = min(max(thrust, 0.0), p.thrust_max)
        return (u * self._tilt + self.disturbance(t)) / m - p.g - p.kd_z * vz / m

    # ------------------------------------------------------------------ integration
    def advance(self, t0: float, t1: float, thrust: float) -> None:
        """Integrate from ``t0`` (must be the current time) to ``t1`` with the thrust held.

        The step is split exactly at payload events inside ``(t0, t1)`` and every segment into
        equal RK4 sub-steps no longer than ``internal_step``.
        """
        if abs(t0 - self.t) > _TIME_TOL * max(1.0, abs(t0)):
            raise ValueError(f"advance from t0={t0!r} but the plant is at t={self.t!r}")
        if t1 < t0:
            raise ValueError("t1 must not be before t0")
        p = self.parameters
        u = min(max(float(thrust), 0.0), p.thrust_max) * self._tilt
        tol0 = _TIME_TOL * max(1.0, abs(t0))
        tol1 = _TIME_TOL * max(1.0, abs(t1))
        cuts = [t0]
        for te, _ in self._events:
            if t0 + tol0 < te < t1 - tol1:
                cuts.append(te)
        cuts.append(t1)
        substeps = 0
        for a, b in zip(cuts[:-1], cuts[1:]):
            substeps += self._segment(a, b, u, self.mass(a))
        self.t = t1
        self.last_substeps = substeps

    def _segment(self, a: float, b: float, u: float, m: float) -> int:
        """RK4 over ``[a, b]`` at constant mass ``m`` and vertical thrust ``u``; returns sub-steps."""
        span = b - a
        if span <= 0.0:
            return 0
        p = self.parameters
        n = max(1, math.ceil(span / p.internal_step - 1e-9))
        dt = span / n
        g = p.g
        kd = p.kd_z
        bias = p.d_bias + self.d_ext
        amp = p.d_amplitude
        om = p.d_omega
        ph = p.d_phase
        sin = math.sin
        ground = p.ground
        z = self.z
        v = self.vz
        half = 0.5 * dt
        for i in range(n):
            t = a + i * dt
            if ground and z <= 0.0 and v <= 0.0:
                # On the ground: stay there unless the net force at rest lifts the vehicle.
                if (u + bias + amp * sin(om * t + ph)) / m - g <= 0.0:
                    z = 0.0
                    v = 0.0
                    continue
            th = t + half
            t1 = t + dt
            d1 = bias + amp * sin(om * t + ph)
            dh = bias + amp * sin(om * th + ph)
            d4 = bias + amp * sin(om * t1 + ph)
            k1z = v
            k1v = (u + d1) / m - g - kd * v / m
            v2 = v + half * k1v
            k2z = v2
            k2v = (u + dh) / m - g - kd * v2 / m
            v3 = v + half * k2v
            k3z = v3
            k3v = (u + dh) / m - g - kd * v3 / m
            v4 = v + dt * k3v
            k4z = v4
            k4v = (u + d4) / m - g - kd * v4 / m
            z = z + dt / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z)
            v = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
            if ground and z < 0.0:
                # Touch-down: inelastic contact, the vehicle never goes below the ground.
                z = 0.0
                v = 0.0
        self.z = z
        self.vz = v
        return n
