"""Independent Python transcription of SPEC.md section 1 (the AltitudeController), for the tests.

Written from the text of SPEC.md only (not from the Rust sources), with the FMU's documented
choices where SPEC is open:

- ``step(tc, h)`` = ``fmi2DoStep``: outputs are computed from the inputs last set and the
  estimator state at tc; then m_hat, d_hat (or the super-twisting integral I) advance by one
  explicit Euler step of length h with the values computed at tc.  The outputs returned are the
  sample at tc (m_hat, d_hat before the update).
- ``initialize()`` = ``fmi2ExitInitializationMode``: outputs from the initial inputs with
  m_hat = m_hat_start, d_hat = d_hat_start, I = 0; nothing advanced.
- adaptation 1 (boundary_layer): update only if |s| <= delta; 2 (always); 3 (off).  After an
  update m_hat is clamped to [m_hat_min, m_hat_max]; d_hat is never clamped.
- r = q/p; P(e) = sign(e)|e|^r; exact D = beta*r*|e|^(r-1)*e' with |e| floored at
  singularity_floor in that factor only when r < 1; printed D = beta*r*sign(e)*|e|^r*e'.
- tilt = cos(phi)cos(theta) floored at cos_tilt_min.
- thrust = clamp(u_put/tilt, thrust_min, thrust_max); saturated = u_put/tilt outside the limits.
- law 2 (stsmc): s = e' + beta_st*e; thrust from eq. 29 with m_nominal; I += h*sign(s) after the
  thrust (sign(0) = 0); outputs m_hat = m_nominal and d_hat = 0; the estimators do not run.
- regressor (SPEC 2.h): 1 (desired) m_hat' = -gamma2*s*(g + az_ref); 2 (command) m_hat' =
  -gamma2*s*u_hat_1z (eq. 26 as printed, v1).
- anti_windup (SPEC 2.g): 1 (freeze) with T = U/tilt the unclamped command (U = m_hat*u_hat_1z -
  d_hat) and push = m_hat'*u_hat_1z - d_hat' (the gated rates): if T > thrust_max and push > 0,
  or T < thrust_min and push < 0, m_hat and d_hat are not updated this step (m_hat is still
  clamped to its bounds).  stsmc: I is not updated if T > thrust_max and s < 0, or
  T < thrust_min and s > 0.  2 (off): always updated (v1).
- observer (SPEC 2.i, v3): 1 (kalman) the law runs on z_hat, vz_hat of a three-state Kalman filter
  x = (z_hat, vz_hat, b_hat); 2 (off) on the measured z, vz (v2).  At the first step after
  initialize() (or the first with the observer on after steps with it off): x = (z, vz, 0),
  P = diag(sigma_z^2, sigma_vz^2, 1).  At every later step: predict with the previous step's
  length h_prev and commanded acceleration a_prev, x- = F x + Gu a_prev, P- = F P F' + Q, then
  update with y = (z, vz): S = H P- H' + Rm, K = P- H' S^-1, x = x- + K (y - H x-),
  P = (I - K H) P-, P = (P + P')/2.  After the law a_prev = (thrust*tilt + d_hat)/m_hat - g with
  the thrust output (after the limits), the floored tilt and the m_hat, d_hat used for it (stsmc:
  m_nominal and 0); h_prev = h.  initialize() computes its outputs with x = (z, vz, 0) and takes
  no sample.  Outputs z_hat, vz_hat: what the law ran on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple


def _sign(x: float) -> float:
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


DEFAULTS: dict[str, float | int] = {
    # Table 2 of the paper / SPEC section 1
    "a0": 10.0,
    "b": 3.0,
    "beta": 1.5,
    "p": 1.0,
    "q": 3.0,
    "delta": 1.0,
    "g": 9.8,
    "k1": 7.5,
    "k2": 8.0,
    "gamma1": 1.5,
    "gamma2": 2.0,
    "beta_st": 1.25,
    "k3": 3.5,
    "k4": 6.0,
    # SPEC sections 1 and 2
    "m_hat_start": 2.0,
    "d_hat_start": 0.0,
    "m_nominal": 2.0,
    "m_hat_min": 0.05,
    "m_hat_max": 1000.0,
    "singularity_floor": 1e-3,
    "thrust_min": 0.0,
    "thrust_max": 1e6,
    "cos_tilt_min": 0.5,
    # enumerations
    "law": 1,  # lrsmc=1, stsmc=2
    "derivative_form": 1,  # exact=1, printed=2
    "adaptation": 1,  # boundary_layer=1, always=2, off=3
    "anti_windup": 1,  # freeze=1, off=2
    "regressor": 1,  # desired=1, command=2
    "observer": 1,  # kalman=1, off=2 (SPEC 2.i, v3)
    # SPEC 2.i
    "sigma_z": 0.01,
    "sigma_vz": 0.02,
    "q_accel": 0.5,
    "q_bias": 2.0,
}

V1 = {"anti_windup": 2, "regressor": 2}
"""The v1 estimator (SPEC v1: no anti-windup, eq. 26's regressor)."""

V2_FRONT = {"observer": 2}
"""The v2 front end: the law on the measured z, vz (SPEC 2.i's ``off``)."""


def _matmul(a: list[list[float]], b: list[list[float]]) -> list[list[float]]:
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def _transpose(a: list[list[float]]) -> list[list[float]]:
    return [list(row) for row in zip(*a)]


class KalmanReference:
    """SPEC 2.i's filter, written from its equations with plain lists (3x3 and 2x2 matrices)."""

    def __init__(self, p: dict[str, Any]) -> None:
        self.p = p
        self.x = [0.0, 0.0, 0.0]
        self.P = [[0.0] * 3 for _ in range(3)]
        self.a_prev = 0.0
        self.h_prev = 0.0
        self.sampled = False

    def unsampled(self, z: float, vz: float) -> None:
        """After initialization: x = (z, vz, 0), no sample taken."""
        self.x = [z, vz, 0.0]
        self.sampled = False

    def sample(self, z: float, vz: float) -> tuple[float, float]:
        p = self.p
        rz, rv = p["sigma_z"] ** 2, p["sigma_vz"] ** 2
        if not self.sampled:
            self.x = [z, vz, 0.0]
            self.P = [[rz, 0.0, 0.0], [0.0, rv, 0.0], [0.0, 0.0, 1.0]]
            self.sampled = True
            return z, vz
        h = self.h_prev
        F = [[1.0, h, h * h / 2.0], [0.0, 1.0, h], [0.0, 0.0, 1.0]]
        Gu = [h * h / 2.0, h, 0.0]
        Q = [[0.0, 0.0, 0.0], [0.0, p["q_accel"] ** 2 * h, 0.0], [0.0, 0.0, p["q_bias"] ** 2 * h]]
        xm = [sum(F[i][k] * self.x[k] for k in range(3)) + Gu[i] * self.a_prev for i in range(3)]
        FP = _matmul(F, self.P)
        Pm = [[v + q for v, q in zip(row, qrow)] for row, qrow in zip(_matmul(FP, _transpose(F)), Q)]
        H = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        HPHt = _matmul(_matmul(H, Pm), _transpose(H))
        S = [[HPHt[0][0] + rz, HPHt[0][1]], [HPHt[1][0], HPHt[1][1] + rv]]
        det = S[0][0] * S[1][1] - S[0][1] * S[1][0]
        S_inv = [[S[1][1] / det, -S[0][1] / det], [-S[1][0] / det, S[0][0] / det]]
        K = _matmul(_matmul(Pm, _transpose(H)), S_inv)
        innovation = [z - xm[0], vz - xm[1]]
        self.x = [xm[i] + K[i][0] * innovation[0] + K[i][1] * innovation[1] for i in range(3)]
        KH = _matmul(K, H)
        I_KH = [[(1.0 if i == j else 0.0) - KH[i][j] for j in range(3)] for i in range(3)]
        Pn = _matmul(I_KH, Pm)
        self.P = [[(Pn[i][j] + Pn[j][i]) / 2.0 for j in range(3)] for i in range(3)]
        return self.x[0], self.x[1]


class Sample(NamedTuple):
    """The controller outputs at one sample, plus internals useful to a test."""

    thrust: float
    m_hat: float
    d_hat: float
    s: float
    e: float
    saturated: bool
    raw: float
    """u_put / tilt before the clamp."""
    z_hat: float = 0.0
    """What the law ran on (SPEC 2.i): the observer's estimates, or z, vz with observer off."""
    vz_hat: float = 0.0
    tilt: float = 1.0
    """The floored tilt factor the command was divided by."""


@dataclass
class ReferenceController:
    """The AltitudeController of SPEC section 1, one sample per :meth:`step`."""

    params: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = set(self.params) - set(DEFAULTS)
        if unknown:
            raise KeyError(f"unknown parameters {sorted(unknown)}")
        p = dict(DEFAULTS)
        p.update(self.params)
        self.p = p
        self.m_hat = float(p["m_hat_start"])
        self.d_hat = float(p["d_hat_start"])
        self.integral = 0.0
        self.inputs = (0.0,) * 7
        self.kalman = KalmanReference(p)
        self.held_steps = 0
        """Steps on which the anti-windup rule held the estimates (or I): lets a test show it ran."""

    def set_inputs(
        self, z: float, vz: float, z_ref: float, vz_ref: float, az_ref: float, phi: float, theta: float
    ) -> None:
        self.inputs = (z, vz, z_ref, vz_ref, az_ref, phi, theta)

    def _evaluate(self, z: float, vz: float) -> tuple[Sample, float]:
        """Outputs from the current inputs (with z, vz what the law runs on) and state; also
        returns u_hat_1z (0 for stsmc)."""
        p = self.p
        _, _, z_ref, vz_ref, az_ref, phi, theta = self.inputs
        g = p["g"]
        e = z - z_ref
        ed = vz - vz_ref
        tilt = math.cos(phi) * math.cos(theta)
        if tilt < p["cos_tilt_min"]:
            tilt = p["cos_tilt_min"]
        if p["law"] == 2:
            s = ed + p["beta_st"] * e
            u = p["m_nominal"] * (
                g + az_ref - p["beta_st"] * ed - p["k3"] * math.sqrt(abs(s)) * _sign(s) - p["k4"] * self.integral
            )
            raw = u / tilt
            m_hat_out = p["m_nominal"]
            d_hat_out = 0.0
            u1z = 0.0
        else:
            r = p["q"] / p["p"]
            abs_ed = abs(ed)
            alpha = p["b"] ** abs_ed - 1.0
            a = p["a0"] + alpha * abs_ed
            abs_e = abs(e)
            power = _sign(e) * abs_e**r
            s = ed + a * e + p["beta"] * power
            if p["derivative_form"] == 2:
                d_term = p["beta"] * r * _sign(e) * abs_e**r * ed
            else:
                base = max(abs_e, p["singularity_floor"]) if r < 1.0 else abs_e
                d_term = p["beta"] * r * base ** (r - 1.0) * ed
            sat = min(max(s / p["delta"], -1.0), 1.0)
            reach = -p["k1"] * math.sqrt(abs(s)) * sat - p["k2"] * math.asinh(s)
            u1z = az_ref + g - a * ed - d_term + reach
            u_put = self.m_hat * u1z - self.d_hat
            raw = u_put / tilt
            m_hat_out = self.m_hat
            d_hat_out = self.d_hat
        lo = p["thrust_min"]
        hi = p["thrust_max"]
        thrust = min(max(raw, lo), hi)
        saturated = raw < lo or raw > hi
        return Sample(thrust, m_hat_out, d_hat_out, s, e, saturated, raw, z, vz, tilt), u1z

    def initialize(self) -> Sample:
        """fmi2ExitInitializationMode: outputs from the initial inputs, nothing advanced."""
        self.m_hat = float(self.p["m_hat_start"])
        self.d_hat = float(self.p["d_hat_start"])
        self.integral = 0.0
        z, vz = self.inputs[0], self.inputs[1]
        self.kalman.unsampled(z, vz)
        return self._evaluate(z, vz)[0]

    def _beyond(self, raw: float, push: float) -> bool:
        """SPEC 2.g: the command is beyond a limit and the update would push it further."""
        p = self.p
        if p["anti_windup"] != 1:
            return False
        return (raw > p["thrust_max"] and push > 0.0) or (raw < p["thrust_min"] and push < 0.0)

    def step(self, tc: float, h: float) -> Sample:
        """fmi2DoStep(tc, h): the sample at tc, then one explicit Euler step of the estimators."""
        p = self.p
        z, vz = self.inputs[0], self.inputs[1]
        if p["observer"] == 1:
            z, vz = self.kalman.sample(z, vz)
        else:
            self.kalman.sampled = False  # switched on again, the filter restarts
        out, u1z = self._evaluate(z, vz)
        if p["observer"] == 1:
            # SPEC 2.i: the acceleration the law's model expects of this command.
            self.kalman.a_prev = (out.thrust * out.tilt + out.d_hat) / out.m_hat - p["g"]
            self.kalman.h_prev = h
        s = out.s
        if p["law"] == 2:
            # I enters U as -k4*m_nominal*I: its update pushes U by -sign(s).
            if not self._beyond(out.raw, -_sign(s)):
                self.integral += h * _sign(s)
            else:
                self.held_steps += 1
        else:
            mode = p["adaptation"]
            if mode == 2 or (mode == 1 and abs(s) <= p["delta"]):
                az_ref = self.inputs[4]
                rho = p["g"] + az_ref if p["regressor"] == 1 else u1z
                d_rate = p["gamma1"] * s
                m_rate = -p["gamma2"] * s * rho
                if not self._beyond(out.raw, m_rate * u1z - d_rate):
                    self.d_hat += h * d_rate
                    self.m_hat += h * m_rate
                else:
                    self.held_steps += 1
            self.m_hat = min(max(self.m_hat, p["m_hat_min"]), p["m_hat_max"])
        return out
