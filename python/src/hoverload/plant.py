"""Pure-Python quadrotor plant: the equations of the ``QuadrotorPlant`` FMU (SPEC section 3).

This module is a transcription of ``src/models/plant/dynamics.rs``: the same equations, the same
splitting of a step and the same order of floating-point operations where it matters, so that this
plant and the FMU agree to the last bits: the FMU's sin, cos, exp and expm1 come from the pure-Rust
``libm`` crate (issue 17), this module's from the C library, at most 1 ulp apart each
(tests/python/test_plant_fmu.py derives the tolerance from that).  Change both together.

State: position ``x, y, z``, velocity ``vx, vy, vz``, Euler angles ``phi, theta, psi`` (Z-Y-X, eq. 1
of the paper), Euler angle rates ``omega_x, omega_y, omega_z`` (phi', theta', psi' of eq. 2) and,
with ``motor_tau > 0``, the actual thrust.  Earth frame, z up::

    [x, y, z]'' = (R*[0, 0, T] + [0, 0, d(t)] - [kd_x vx, kd_y vy, kd_z vz]) / m(t) - [0, 0, g]
    phi''   = theta' psi' (Iyy - Izz)/Ixx + (tau_x - kd_phi phi')/Ixx
    theta'' = phi' psi' (Izz - Ixx)/Iyy + (tau_y - kd_theta theta')/Iyy
    psi''   = phi' theta' (Ixx - Iyy)/Izz + (tau_z - kd_psi psi')/Izz
    T = clamp(thrust, 0, thrust_max), or T' = (clamp(thrust) - T)/motor_tau with motor lag
    d(t) = d_bias + d_amplitude*sin(d_omega*t + d_phase) + d_ext
    m(t) = m_start + sum(load_delta_i for every event i with load_time_i <= t)

with classical fourth-order Runge-Kutta, except the motor lag: linear with the command held over the
step, it is solved exactly (T(t + s) = c + (T(t) - c)*exp(-s/motor_tau), stable for every motor_tau),
and the RK4 stages take thrust values that integrate its transient into velocity and position exactly
(:func:`lag_over`, ``Lag`` in dynamics.rs).  A communication step ``[t0, t1]`` is first split exactly
at the payload events that fall strictly inside it; each resulting segment is then split into the
smallest number of *equal* sub-steps no longer than ``internal_step``.  The mass is constant on a
segment (its value at the segment's start), and d(t) is evaluated at every RK4 stage time.

Ground (``ground`` true): at the start of each sub-step a vehicle with z <= 0, vz <= 0 whose
vertical acceleration at rest is <= 0 rests, and is held at z = 0, vz = 0 after the sub-step; a
vehicle that would end a sub-step below z = 0 stops there (z = 0, vz = 0).  Only the vertical channel
is constrained.

Parameter names are those of the ``QuadrotorPlant`` FMU, so a scenario can drive either this plant
or the FMU with the same dictionary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Mapping

__all__ = ["OUTPUT_NAMES", "STATE_NAMES", "PlantParameters", "PlantStepError", "QuadrotorPlant"]

# Two instants closer than this (relative to max(1, |t|)) are the same instant: a payload event
# computed as 20.0 and a communication point computed as 20000*0.001 must coincide.
_TIME_TOL = 1e-9

STATE_NAMES: tuple[str, ...] = (
    "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "omega_x", "omega_y", "omega_z",
)
"""The states that are outputs of the FMU, in the FMU's state order."""

OUTPUT_NAMES: tuple[str, ...] = (
    "x", "y", "z", "vx", "vy", "vz", "az", "phi", "theta", "psi", "omega_x", "omega_y", "omega_z",
    "mass", "d",
)
"""The outputs of the ``QuadrotorPlant`` FMU, in its value-reference order."""

_STATE_MESSAGES = (*STATE_NAMES, "actual thrust (motor lag state)")

MAX_SUBSTEPS = 10_000_000
"""Most RK4 sub-steps one step may take; a longer step is refused before integrating (dynamics.rs)."""


class PlantStepError(RuntimeError):
    """A step cannot be completed (the FMU answers ``fmi2Discard`` and asks to be terminated)."""


@dataclass
class PlantParameters:
    """Parameters of the plant; names and defaults as SPEC section 3 ``QuadrotorPlant``."""

    m_start: float = 2.0
    """Mass at the start, before any payload event [kg]."""
    l: float = 0.2  # noqa: E741 - the FMI name
    """Arm length [m]; documentation only: the inputs are torques."""
    Ixx: float = 1.25
    """Moment of inertia about the body x axis [kg.m2]."""
    Iyy: float = 1.25
    """Moment of inertia about the body y axis [kg.m2]."""
    Izz: float = 2.5
    """Moment of inertia about the body z axis [kg.m2]."""
    kd_x: float = 0.010
    """Linear drag on vx [N.s/m]."""
    kd_y: float = 0.010
    """Linear drag on vy [N.s/m]."""
    kd_z: float = 0.010
    """Linear drag on vz [N.s/m]."""
    kd_phi: float = 0.012
    """Rotational drag on the roll rate [N.m.s]."""
    kd_theta: float = 0.012
    """Rotational drag on the pitch rate [N.m.s]."""
    kd_psi: float = 0.012
    """Rotational drag on the yaw rate [N.m.s]."""
    g: float = 9.8
    """Gravity [m/s2]."""
    z_start: float = 0.0
    """Initial altitude [m] (>= 0 when ``ground``)."""
    vz_start: float = 0.0
    """Initial vertical velocity [m/s]."""
    phi_start: float = 0.0
    """Initial roll angle [rad]."""
    theta_start: float = 0.0
    """Initial pitch angle [rad]."""
    psi_start: float = 0.0
    """Initial yaw angle [rad]."""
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
    motor_tau: float = 0.0
    """Time constant of the first-order motor lag [s] (0: none)."""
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

    def load_pairs(self) -> list[tuple[float, float]]:
        """All four ``(load_time_i, load_delta_i)`` in index order, zero deltas included."""
        return [
            (float(self.load_time_1), float(self.load_delta_1)),
            (float(self.load_time_2), float(self.load_delta_2)),
            (float(self.load_time_3), float(self.load_delta_3)),
            (float(self.load_time_4), float(self.load_delta_4)),
        ]

    def events(self) -> list[tuple[float, float]]:
        """The payload events ``(time, delta)`` with a non-zero delta, sorted by time (stable)."""
        return sorted(((t, dm) for t, dm in self.load_pairs() if dm != 0.0), key=lambda e: e[0])


def _tol(t: float) -> float:
    return _TIME_TOL * max(1.0, abs(t))


def _clamp(thrust: float, thrust_max: float) -> float:
    # f64::max(0).min(thrust_max) of the Rust plant.
    return min(max(thrust, 0.0), thrust_max)


def _nan_sin(x: float) -> float:
    return math.sin(x) if math.isfinite(x) else math.nan


def _nan_cos(x: float) -> float:
    return math.cos(x) if math.isfinite(x) else math.nan


def lag_over(dt: float, motor_tau: float) -> tuple[float, float, float]:
    """The exact motor lag over a sub-step of length ``dt`` (``motor_tau > 0``): ``(decay, mid, end)``.

    With A = T(t) - c the lag state ends at c + A*decay (decay = exp(-dt/motor_tau)) and the four
    RK4 stages take the thrust c + A*(1, mid, mid, end), chosen so that RK4 integrates the transient
    exactly into the velocity (its mean p1) and the position (its first moment p2); see ``Lag`` in
    dynamics.rs, whose operations these are.
    """
    x = dt / motor_tau
    decay = math.exp(-x)
    if x < 1.0:
        s = 1.0
        j = 20.0
        while j >= 3.0:
            s = 1.0 - x / j * s
            j -= 1.0
        p1, p2 = -math.expm1(-x) / x, 0.5 * s
    else:
        p1 = -math.expm1(-x) / x
        p2 = (1.0 - p1) / x
    mid = 3.0 * p2 - 0.5
    return decay, mid, 6.0 * p1 - 1.0 - 4.0 * mid


def substeps(span: float, internal_step: float) -> int:
    """Number of equal sub-steps of a segment: smallest n with span/n <= internal_step, >= 1."""
    n = math.ceil(span / internal_step - 1e-9)
    return n if n >= 1 else 1


class QuadrotorPlant:
    """The quadrotor of the ``QuadrotorPlant`` FMU; see the module docstring for the model.

    Typical use by a master::

        plant = QuadrotorPlant(PlantParameters(z_start=5.0))
        plant.advance(tc, tc + h, thrust)   # inputs held constant over the step
        plant.z, plant.vz, plant.outputs()["az"]

    ``thrust`` is the commanded thrust at the start (the FMU's ``thrust`` input when it leaves
    initialization mode): the actual thrust of the motor lag starts at its clamped value.
    """

    def __init__(
        self,
        parameters: PlantParameters | Mapping[str, Any] | None = None,
        thrust: float = 0.0,
        start_time: float = 0.0,
    ) -> None:
        if parameters is None:
            parameters = PlantParameters()
        elif not isinstance(parameters, PlantParameters):
            parameters = PlantParameters.from_mapping(parameters)
        p = parameters
        if not p.internal_step > 0.0:
            raise ValueError("internal_step must be > 0")
        if not p.m_start > 0.0:
            raise ValueError("m_start must be > 0")
        if not p.motor_tau >= 0.0:
            raise ValueError("motor_tau must be >= 0")
        if p.ground and p.z_start < 0.0:
            raise ValueError(f"z_start = {p.z_start} m is below the ground (ground = True)")
        self.parameters: PlantParameters = p
        self._pairs = p.load_pairs()
        self._events = p.events()
        # Every value m(t) can take: the events enter in time order (dynamics.rs mass_profile).
        m = p.m_start
        for i, (te, dm) in enumerate(self._events):
            m += dm
            last = i + 1 == len(self._events) or self._events[i + 1][0] != te
            if last and m <= 0.0:
                raise ValueError(f"the mass after the payload events at t = {te} s would be {m} kg")
        self.t: float = float(start_time)
        """Time of the current state [s]."""
        self.x: float = 0.0
        self.y: float = 0.0
        self.z: float = float(p.z_start)
        """Altitude [m]."""
        self.vx: float = 0.0
        self.vy: float = 0.0
        self.vz: float = float(p.vz_start)
        """Vertical velocity [m/s]."""
        self.phi: float = float(p.phi_start)
        self.theta: float = float(p.theta_start)
        self.psi: float = float(p.psi_start)
        self.omega_x: float = 0.0
        self.omega_y: float = 0.0
        self.omega_z: float = 0.0
        self.thrust: float = float(thrust)
        """Commanded thrust held over the last step (or the start command) [N]."""
        self.thrust_actual: float = _clamp(float(thrust), p.thrust_max)
        """Thrust the rotors produce [N]: the motor lag state, or the clamped command."""
        self.tau_x: float = 0.0
        self.tau_y: float = 0.0
        self.tau_z: float = 0.0
        self.d_ext: float = 0.0
        """Extra vertical force [N] added to d(t) (input of the FMU of the same name)."""
        self.last_substeps: int = 0
        """Number of RK4 sub-steps taken by the last :meth:`advance`."""
        self._sin = math.sin
        self._cos = math.cos

    # ------------------------------------------------------------------ model functions
    def mass(self, t: float) -> float:
        """Mass at time ``t`` [kg]: events with ``load_time <= t`` have happened."""
        limit = t + _tol(t)
        m = self.parameters.m_start
        for te, dm in self._pairs:
            if dm != 0.0 and te <= limit:
                m += dm
        return m

    def disturbance(self, t: float) -> float:
        """Vertical disturbance force d(t) [N], including ``d_ext``."""
        p = self.parameters
        return p.d_bias + p.d_amplitude * math.sin(p.d_omega * t + p.d_phase) + self.d_ext

    def acceleration(self, t: float, vz: float, thrust: float, mass: float | None = None) -> float:
        """z'' [m/s2] at time ``t`` for velocity ``vz``, the current attitude and an acting thrust
        (clamped here); no ground."""
        p = self.parameters
        m = self.mass(t) if mass is None else mass
        fz = math.cos(self.theta) * math.cos(self.phi) * _clamp(thrust, p.thrust_max)
        return (fz + self.disturbance(t) - p.kd_z * vz) / m - p.g

    def state(self) -> list[float]:
        """The 13 states in the FMU's order (the 12 of :data:`STATE_NAMES`, then the actual thrust)."""
        return [
            self.x, self.y, self.z, self.vx, self.vy, self.vz, self.phi, self.theta, self.psi,
            self.omega_x, self.omega_y, self.omega_z, self.thrust_actual,
        ]

    def _set_state(self, y: list[float]) -> None:
        (self.x, self.y, self.z, self.vx, self.vy, self.vz, self.phi, self.theta, self.psi,
         self.omega_x, self.omega_y, self.omega_z, self.thrust_actual) = y

    def _derivative_function(self, m: float):  # type: ignore[no-untyped-def]
        """The state derivative f(t, y) at mass ``m`` with the held inputs (dynamics.rs order)."""
        p = self.parameters
        sin = self._sin
        cos = self._cos
        lag = p.motor_tau > 0.0
        tau_m = p.motor_tau
        command = _clamp(self.thrust, p.thrust_max)
        kd_x, kd_y, kd_z = p.kd_x, p.kd_y, p.kd_z
        kd_phi, kd_theta, kd_psi = p.kd_phi, p.kd_theta, p.kd_psi
        ixx, iyy, izz = p.Ixx, p.Iyy, p.Izz
        g = p.g
        d_bias, d_amp, d_om, d_ph, d_ext = p.d_bias, p.d_amplitude, p.d_omega, p.d_phase, self.d_ext
        tau_x, tau_y, tau_z = self.tau_x, self.tau_y, self.tau_z

        def f(t: float, y: list[float]) -> list[float]:
            thrust = y[12] if lag else command
            sr = sin(y[6])
            cr = cos(y[6])
            sp = sin(y[7])
            cp = cos(y[7])
            sy = sin(y[8])
            cy = cos(y[8])
            # R*[0, 0, T]: the third column of eq. 1, as dynamics.rs thrust_axis builds it.
            fx = (cy * sp * cr + sy * sr) * thrust
            fy = (sy * sp * cr - cy * sr) * thrust
            fz = (cp * cr) * thrust
            d = d_bias + d_amp * sin(d_om * t + d_ph) + d_ext
            wx = y[9]
            wy = y[10]
            wz = y[11]
            return [
                y[3],
                y[4],
                y[5],
                (fx - kd_x * y[3]) / m,
                (fy - kd_y * y[4]) / m,
                (fz + d - kd_z * y[5]) / m - g,
                wx,
                wy,
                wz,
                wy * wz * (iyy - izz) / ixx + (tau_x - kd_phi * wx) / ixx,
                wx * wz * (izz - ixx) / iyy + (tau_y - kd_theta * wy) / iyy,
                wx * wy * (ixx - iyy) / izz + (tau_z - kd_psi * wz) / izz,
                (command - y[12]) / tau_m if lag else 0.0,
            ]

        return f

    def _resting(self, f, t: float, y: list[float]) -> bool:  # type: ignore[no-untyped-def]
        """On the ground and unable to lift (decided with vz = 0)."""
        if not (self.parameters.ground and y[2] <= 0.0 and y[5] <= 0.0):
            return False
        rest = list(y)
        rest[5] = 0.0
        return f(t, rest)[5] <= 0.0

    def outputs(self) -> dict[str, float]:
        """The FMU's outputs at the current time :attr:`t` with the held inputs."""
        t = self.t
        y = self.state()
        m = self.mass(t)
        f = self._derivative_function(m)
        az = 0.0 if self._resting(f, t, y) else f(t, y)[5]
        values = dict(zip(STATE_NAMES, y))
        values["az"] = az
        values["mass"] = m
        values["d"] = self.disturbance(t)
        return {name: values[name] for name in OUTPUT_NAMES}

    # ------------------------------------------------------------------ integration
    def advance(
        self,
        t0: float,
        t1: float,
        thrust: float,
        tau_x: float = 0.0,
        tau_y: float = 0.0,
        tau_z: float = 0.0,
        d_ext: float | None = None,
    ) -> None:
        """Integrate from ``t0`` (must be the current time) to ``t1`` with the inputs held.

        ``d_ext`` None keeps :attr:`d_ext`.  The step is split exactly at payload events inside
        ``(t0, t1)`` and every segment into equal RK4 sub-steps no longer than ``internal_step``.
        Raises :class:`PlantStepError` (and keeps the state at ``t0``) where the FMU discards.
        """
        if abs(t0 - self.t) > _tol(t0):
            raise ValueError(f"advance from t0={t0!r} but the plant is at t={self.t!r}")
        if t1 < t0:
            raise ValueError("t1 must not be before t0")
        p = self.parameters
        self.thrust = float(thrust)
        self.tau_x = float(tau_x)
        self.tau_y = float(tau_y)
        self.tau_z = float(tau_z)
        if d_ext is not None:
            self.d_ext = float(d_ext)
        y = self.state()
        if not p.motor_tau > 0.0:
            y[12] = _clamp(self.thrust, p.thrust_max)
        y0 = list(y)
        lo = t0 + _tol(t0)
        hi = t1 - _tol(t1)
        cuts = [t0]
        for te, _ in self._events:
            if lo < te < hi:
                cuts.append(te)
        cuts.append(t1)
        planned = 0
        for a, b in zip(cuts[:-1], cuts[1:]):
            if b - a > 0.0:
                ratio = (b - a) / p.internal_step
                planned += substeps(b - a, p.internal_step) if ratio < 2.0 * MAX_SUBSTEPS else MAX_SUBSTEPS + 1
        if planned > MAX_SUBSTEPS or not math.isfinite(t1 - t0):
            raise PlantStepError(
                f"the step needs {planned} RK4 sub-steps, more than the {MAX_SUBSTEPS} allowed in one step; "
                "take shorter communication steps"
            )
        try:
            y, total = self._integrate(cuts, y)
        except ValueError:
            # math.sin of a non-finite angle raises where Rust's f64::sin gives NaN: redo the step
            # with NaN-propagating trigonometry, so the same state is reported as non-finite.
            self._sin, self._cos = _nan_sin, _nan_cos
            try:
                y, total = self._integrate(cuts, y0)
            finally:
                self._sin, self._cos = math.sin, math.cos
        m1 = self.mass(t1)
        if not m1 > 0.0:
            raise PlantStepError(f"the mass is {m1} kg (not positive) from t = {t1} s on")
        for name, value in zip(_STATE_MESSAGES, y):
            if not math.isfinite(value):
                raise PlantStepError(f"the state {name} became {value} (not finite)")
        self._set_state(y)
        self.t = t1
        self.last_substeps = total

    def _integrate(self, cuts: list[float], y: list[float]) -> tuple[list[float], int]:
        """RK4 over the segments between ``cuts`` from state ``y``; returns the state and sub-steps."""
        total = 0
        for a, b in zip(cuts[:-1], cuts[1:]):
            span = b - a
            if span <= 0.0:
                continue
            m = self.mass(a)
            if not m > 0.0:
                raise PlantStepError(f"the mass is {m} kg (not positive) from t = {a} s on")
            n = substeps(span, self.parameters.internal_step)
            y = self._segment(a, span / n, n, y, m)
            total += n
        return y, total

    def _segment(self, a: float, dt: float, n: int, y: list[float], m: float) -> list[float]:
        """``n`` RK4 sub-steps of length ``dt`` from ``a`` at constant mass ``m``."""
        if y[9] == 0.0 and y[10] == 0.0 and y[11] == 0.0 and self.tau_x == 0.0 and self.tau_y == 0.0 and (
            self.tau_z == 0.0
        ):
            return self._segment_fixed_attitude(a, dt, n, y, m)
        return self._segment_general(a, dt, n, y, m)

    def _segment_general(self, a: float, dt: float, n: int, y: list[float], m: float) -> list[float]:
        """:meth:`_segment` for any state: RK4 on all 13 states, as ``rk4_substep`` in dynamics.rs."""
        p = self.parameters
        f = self._derivative_function(m)
        ground = p.ground
        resting = self._resting
        lag = p.motor_tau > 0.0
        decay, mid, end = lag_over(dt, p.motor_tau) if lag else (0.0, 0.0, 0.0)
        command = _clamp(self.thrust, p.thrust_max)
        half = 0.5 * dt
        sixth = dt / 6.0
        r = range(13)
        for i in range(n):
            t = a + i * dt
            rest = ground and resting(f, t, y)
            th = t + half
            t1 = t + dt
            transient = y[12] - command
            k1 = f(t, y)
            y2 = [y[j] + half * k1[j] for j in r]
            if lag:
                y2[12] = command + transient * mid
            k2 = f(th, y2)
            y3 = [y[j] + half * k2[j] for j in r]
            if lag:
                y3[12] = command + transient * mid
            k3 = f(th, y3)
            y4 = [y[j] + dt * k3[j] for j in r]
            if lag:
                y4[12] = command + transient * end
            k4 = f(t1, y4)
            y = [y[j] + sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) for j in r]
            if lag:
                y[12] = command + transient * decay
            if ground and (rest or y[2] < 0.0):
                # Resting, or touch-down: inelastic contact, never below the ground.
                y[2] = 0.0
                y[5] = 0.0
        return y

    def _segment_fixed_attitude(self, a: float, dt: float, n: int, y: list[float], m: float) -> list[float]:
        """:meth:`_segment` when no torque acts and the angle rates are 0 (the altitude experiments).

        The attitude then stays exactly constant (every attitude derivative is exactly 0), so the
        general RK4 reduces to these scalar operations on x, y, z, their velocities and the actual
        thrust, with R computed once: the same floating-point operations in the same order, hence
        the same numbers as the general path (a test checks it), about six times faster.
        """
        p = self.parameters
        sin = self._sin
        cos = self._cos
        sr = sin(y[6])
        cr = cos(y[6])
        sp = sin(y[7])
        cp = cos(y[7])
        sy = sin(y[8])
        cy = cos(y[8])
        rx = cy * sp * cr + sy * sr
        ry = sy * sp * cr - cy * sr
        rz = cp * cr
        lag = p.motor_tau > 0.0
        decay, mid, end = lag_over(dt, p.motor_tau) if lag else (0.0, 0.0, 0.0)
        command = _clamp(self.thrust, p.thrust_max)
        kd_x, kd_y, kd_z = p.kd_x, p.kd_y, p.kd_z
        g = p.g
        d_bias, d_amp, d_om, d_ph, d_ext = p.d_bias, p.d_amplitude, p.d_omega, p.d_phase, self.d_ext
        ground = p.ground
        px, py, pz, vx, vy, vz, thr = y[0], y[1], y[2], y[3], y[4], y[5], y[12]
        half = 0.5 * dt
        sixth = dt / 6.0
        for i in range(n):
            t = a + i * dt
            th = t + half
            t1 = t + dt
            d1 = d_bias + d_amp * sin(d_om * t + d_ph) + d_ext
            dh = d_bias + d_amp * sin(d_om * th + d_ph) + d_ext
            d4 = d_bias + d_amp * sin(d_om * t1 + d_ph) + d_ext
            # stage 1
            u = thr if lag else command
            rest = ground and pz <= 0.0 and vz <= 0.0 and (rz * u + d1 - kd_z * 0.0) / m - g <= 0.0
            k1vx = (rx * u - kd_x * vx) / m
            k1vy = (ry * u - kd_y * vy) / m
            k1vz = (rz * u + d1 - kd_z * vz) / m - g
            transient = thr - command
            # stage 2
            vx2 = vx + half * k1vx
            vy2 = vy + half * k1vy
            vz2 = vz + half * k1vz
            thr2 = command + transient * mid
            u = thr2 if lag else command
            k2vx = (rx * u - kd_x * vx2) / m
            k2vy = (ry * u - kd_y * vy2) / m
            k2vz = (rz * u + dh - kd_z * vz2) / m - g
            # stage 3
            vx3 = vx + half * k2vx
            vy3 = vy + half * k2vy
            vz3 = vz + half * k2vz
            thr3 = thr2
            u = thr3 if lag else command
            k3vx = (rx * u - kd_x * vx3) / m
            k3vy = (ry * u - kd_y * vy3) / m
            k3vz = (rz * u + dh - kd_z * vz3) / m - g
            # stage 4
            vx4 = vx + dt * k3vx
            vy4 = vy + dt * k3vy
            vz4 = vz + dt * k3vz
            thr4 = command + transient * end
            u = thr4 if lag else command
            k4vx = (rx * u - kd_x * vx4) / m
            k4vy = (ry * u - kd_y * vy4) / m
            k4vz = (rz * u + d4 - kd_z * vz4) / m - g
            px = px + sixth * (vx + 2.0 * vx2 + 2.0 * vx3 + vx4)
            py = py + sixth * (vy + 2.0 * vy2 + 2.0 * vy3 + vy4)
            pz = pz + sixth * (vz + 2.0 * vz2 + 2.0 * vz3 + vz4)
            vx = vx + sixth * (k1vx + 2.0 * k2vx + 2.0 * k3vx + k4vx)
            vy = vy + sixth * (k1vy + 2.0 * k2vy + 2.0 * k3vy + k4vy)
            vz = vz + sixth * (k1vz + 2.0 * k2vz + 2.0 * k3vz + k4vz)
            if lag:
                thr = command + transient * decay
            if ground and (rest or pz < 0.0):
                pz = 0.0
                vz = 0.0
        out = list(y)
        out[0], out[1], out[2], out[3], out[4], out[5], out[12] = px, py, pz, vx, vy, vz, thr
        return out
