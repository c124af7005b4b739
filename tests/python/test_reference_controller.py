"""The test-side transcription of SPEC section 1 against values worked out by hand.

These pin the transcription itself, so that the FMU comparison in test_closed_loop.py compares
against something known to be right.  The observer (SPEC 2.i) is pinned at the end: its first two
samples by hand, and noise-free tracking of a commanded acceleration.
"""

from __future__ import annotations

import math

import pytest

from reference_controller import ReferenceController

G = 9.8


def ctrl(**params: float) -> ReferenceController:
    """The law on the raw inputs (``observer=off``) unless asked: the tests below pin the law."""
    return ReferenceController({"observer": 2, **params})


def test_hover_at_rest_commands_weight_over_tilt() -> None:
    c = ctrl(m_hat_start=2.5)
    c.set_inputs(5.0, 0.0, 5.0, 0.0, 0.0, 0.3, 0.2)
    out = c.initialize()
    assert out.thrust == pytest.approx(2.5 * G / (math.cos(0.3) * math.cos(0.2)), rel=1e-15)
    assert (out.s, out.e, out.saturated) == (0.0, 0.0, False)


def test_hover_subtracts_d_hat() -> None:
    c = ctrl(m_hat_start=2.0, d_hat_start=1.5)
    c.set_inputs(1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    assert c.initialize().thrust == pytest.approx(2.0 * G - 1.5, rel=1e-15)


def test_tilt_is_floored() -> None:
    c = ctrl()
    c.set_inputs(0.0, 0.0, 0.0, 0.0, 0.0, 1.4, 0.0)  # cos 1.4 = 0.17 < 0.5
    assert c.initialize().thrust == pytest.approx(2.0 * G / 0.5, rel=1e-15)


def test_az_ref_feeds_forward() -> None:
    c = ctrl()
    c.set_inputs(0.0, 0.0, 0.0, 0.0, 1.2, 0.0, 0.0)
    assert c.initialize().thrust == pytest.approx(2.0 * (G + 1.2), rel=1e-15)


def test_first_sample_of_a_5m_step_lrsmc() -> None:
    # e = -5, e' = 0: a = a0 = 10, P = -125, s = -50 - 1.5*125 = -237.5, D = 0, sat = -1,
    # R = 7.5*sqrt(237.5) + 8*asinh(237.5), u1z = g + R, thrust = 2*u1z.
    c = ctrl()
    c.set_inputs(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    out = c.initialize()
    assert out.s == -237.5 and out.e == -5.0
    u1z = G + 7.5 * math.sqrt(237.5) + 8 * math.asinh(237.5)
    assert out.thrust == pytest.approx(2 * u1z, rel=1e-14)
    assert out.thrust == pytest.approx(349.0, abs=1.0)  # SPEC 2.f: "a 349 N spike on a 5 m step"
    # outside the boundary layer the estimates are held
    c.step(0.0, 1e-3)
    again = c.step(1e-3, 1e-3)
    assert (again.m_hat, again.d_hat) == (2.0, 0.0)


def test_learning_rate_term() -> None:
    # e = 0, e' = 0.1: a = 10 + (3^0.1 - 1)*0.1, s = 0.1, D = 0 (|e|^2 factor), sat = 0.1,
    # R = -7.5*sqrt(0.1)*0.1 - 8*asinh(0.1), u1z = g - a*0.1 + R (about 7.76).
    c = ctrl()
    c.set_inputs(2.0, 0.1, 2.0, 0.0, 0.0, 0.0, 0.0)
    out = c.initialize()
    a = 10 + (3**0.1 - 1) * 0.1
    u1z = G - a * 0.1 - 7.5 * math.sqrt(0.1) * 0.1 - 8 * math.asinh(0.1)
    assert out.s == 0.1
    assert out.thrust == pytest.approx(2 * u1z, rel=1e-14)
    assert out.thrust == pytest.approx(15.53, abs=0.01)


def test_exact_derivative_term_r3() -> None:
    # e = 0.1, e' = -0.2: D = 1.5*3*0.01*(-0.2) = -0.009
    c = ctrl()
    c.set_inputs(1.1, -0.2, 1.0, 0.0, 0.0, 0.0, 0.0)
    out = c.initialize()
    e, ed = 1.1 - 1.0, -0.2
    a = 10 + (3**0.2 - 1) * 0.2
    s = ed + a * e + 1.5 * e**3
    d_term = 1.5 * 3 * e**2 * ed
    sat = s / 1.0
    u1z = G - a * ed - d_term - 7.5 * math.sqrt(abs(s)) * sat - 8 * math.asinh(s)
    assert out.s == pytest.approx(s, rel=1e-14)
    assert out.thrust == pytest.approx(2 * u1z, rel=1e-13)


def test_printed_derivative_term_differs_in_sign_below_setpoint() -> None:
    # e = -0.1, e' = 0.2: exact D = 4.5*0.01*0.2 = +0.009; printed D = 4.5*(-1)*0.001*0.2 = -0.0009
    exact = ctrl()
    printed = ctrl(derivative_form=2)
    for c in (exact, printed):
        c.set_inputs(0.9, 0.2, 1.0, 0.0, 0.0, 0.0, 0.0)
    u_exact = exact.initialize().thrust
    u_printed = printed.initialize().thrust
    assert (u_printed - u_exact) / 2.0 == pytest.approx(0.009 - (-0.0009), rel=1e-9)


def test_fractional_power_uses_the_singularity_floor() -> None:
    # p=3, q=1 (r=1/3), e = 0, e' = 0.1: P = 0, s = 0.1, D = 1.5/3 * (1e-3)^(-2/3) * 0.1 = 5.0
    c = ctrl(p=3.0, q=1.0)
    c.set_inputs(0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0)
    out = c.initialize()
    a = 10 + (3**0.1 - 1) * 0.1
    d_term = 1.5 / 3 * (1e-3) ** (-2 / 3) * 0.1
    assert d_term == pytest.approx(5.0, rel=1e-12)
    u1z = G - a * 0.1 - d_term - 7.5 * math.sqrt(0.1) * 0.1 - 8 * math.asinh(0.1)
    assert out.thrust == pytest.approx(2 * u1z, rel=1e-13)
    # above the floor the true |e| is used: e = -0.008, |e|^(-2/3) = 25
    c.set_inputs(-0.008, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0)
    out = c.initialize()
    s = 0.1 + a * -0.008 + 1.5 * -(0.008 ** (1 / 3))
    assert out.s == pytest.approx(s, rel=1e-13)
    d_term = 0.5 * 25.0 * 0.1
    sat = max(-1.0, s)
    u1z = G - a * 0.1 - d_term - 7.5 * math.sqrt(abs(s)) * sat - 8 * math.asinh(s)
    assert out.thrust == pytest.approx(2 * u1z, rel=1e-12)


@pytest.mark.parametrize("regressor", [1, 2], ids=["desired", "command"])
def test_estimator_update_inside_boundary_layer_is_euler_and_delayed(regressor: int) -> None:
    # e = 0.01, e' = 0: s = 0.1 + 1.5e-6, inside |s| <= 1
    h = 1e-3
    c = ctrl(regressor=regressor)
    c.set_inputs(5.01, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    first = c.step(0.0, h)
    assert (first.m_hat, first.d_hat) == (2.0, 0.0)  # the sample at tc, before the update
    s = first.s
    e = 5.01 - 5.0
    assert s == pytest.approx(10 * e + 1.5 * e**3, rel=1e-12)
    u1z = G - 7.5 * math.sqrt(s) * s - 8 * math.asinh(s)
    rho = G if regressor == 1 else u1z  # SPEC 2.h: g + az_ref (az_ref = 0) or u_hat_1z
    second = c.step(h, h)
    assert second.d_hat == pytest.approx(h * 1.5 * s, rel=1e-12)
    assert second.m_hat == pytest.approx(2.0 - h * 2.0 * s * rho, rel=1e-12)
    assert second.thrust == pytest.approx(second.m_hat * u1z - second.d_hat, rel=1e-12)


@pytest.mark.parametrize("mode, updates", [(1, False), (2, True), (3, False)])
def test_adaptation_modes_outside_the_layer(mode: int, updates: bool) -> None:
    c = ctrl(adaptation=mode)
    c.set_inputs(4.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)  # s = -10 - 1.5 = -11.5
    c.step(0.0, 1e-3)
    out = c.step(1e-3, 1e-3)
    assert (out.m_hat != 2.0) is updates
    assert (out.d_hat != 0.0) is updates
    if updates:
        assert out.d_hat == pytest.approx(1e-3 * 1.5 * -11.5, rel=1e-12)


def test_off_never_updates_even_inside_the_layer() -> None:
    c = ctrl(adaptation=3)
    c.set_inputs(5.01, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    for k in range(5):
        out = c.step(k * 1e-3, 1e-3)
    assert (out.m_hat, out.d_hat) == (2.0, 0.0)


def test_m_hat_is_clamped_after_update_but_d_hat_is_not() -> None:
    # e = 1: s = 11.5 > 0 and u1z < 0, so m_hat' = -gamma2*s*u1z > 0 (about +900 kg/s) with the
    # printed regressor; v1 (no anti-windup: the command is below 0 N here)
    c = ctrl(adaptation=2, m_hat_min=1.9, m_hat_max=2.05, gamma1=1000.0, regressor=2, anti_windup=2)
    c.set_inputs(6.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    c.step(0.0, 0.1)
    out = c.step(0.1, 0.1)
    assert out.m_hat == 2.05
    assert out.d_hat == pytest.approx(0.1 * 1000.0 * 11.5, rel=1e-12)  # never clamped
    # e = 0.01: s = 0.1 > 0 and u1z > 0, so m_hat' < 0 (about -1.75 kg/s); 1 s step: clamp low
    low = ctrl(m_hat_min=1.9)
    low.set_inputs(5.01, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    low.step(0.0, 1.0)
    assert low.step(1.0, 1.0).m_hat == 1.9


def test_thrust_saturation_flags() -> None:
    c = ctrl(thrust_max=100.0)
    c.set_inputs(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    out = c.initialize()
    assert out.thrust == 100.0 and out.saturated and out.raw > 300.0
    low = ctrl()
    low.set_inputs(10.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)  # far above: negative command
    out = low.initialize()
    assert out.thrust == 0.0 and out.saturated and out.raw < 0.0


def test_super_twisting_first_samples() -> None:
    # e = -5, e' = 0: s = -6.25, thrust = 2*(g + 3.5*2.5) = 37.1; I = -h after the step.
    h = 1e-3
    c = ctrl(law=2)
    c.set_inputs(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    first = c.step(0.0, h)
    assert first.s == -6.25
    assert first.thrust == pytest.approx(2 * (G + 3.5 * 2.5), rel=1e-15)
    assert (first.m_hat, first.d_hat) == (2.0, 0.0)
    second = c.step(h, h)
    assert second.thrust == pytest.approx(2 * (G + 3.5 * 2.5 + 6 * h), rel=1e-15)


def test_super_twisting_uses_m_nominal_and_sign_zero() -> None:
    c = ctrl(law=2, m_nominal=3.0, m_hat_start=7.0)
    c.set_inputs(5.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0)
    for k in range(10):
        out = c.step(k * 0.01, 0.01)
    assert out.thrust == pytest.approx(3.0 * G, rel=1e-15)  # s = 0: sign(0) = 0, I stays 0
    assert (out.m_hat, out.d_hat) == (3.0, 0.0)
    c.set_inputs(5.0, 0.1, 5.0, 0.0, 0.0, 0.0, 0.0)  # s = 0.1, I grows
    c.step(0.1, 0.01)
    out = c.step(0.11, 0.01)
    s = 0.1
    expected = 3.0 * (G - 1.25 * 0.1 - 3.5 * math.sqrt(s) - 6 * 0.01)
    assert out.thrust == pytest.approx(expected, rel=1e-14)


# ---------------------------------------------------------------- SPEC 2.g anti-windup, by hand
def test_freeze_holds_lrsmc_estimates_only_when_pushed_into_a_limit() -> None:
    # e = 0, e' = -0.5: s = -0.5 (inside the layer); u1z = 9.8 + a*0.5 + 7.5*sqrt(0.5)*0.5 + 8*asinh(0.5)
    a = 10 + (3**0.5 - 1) * 0.5
    u1z = G + a * 0.5 + 7.5 * math.sqrt(0.5) * 0.5 + 8 * math.asinh(0.5)
    # m_hat' = -2*(-0.5)*9.8 = 9.8 > 0, d_hat' = -0.75: push = 9.8*u1z + 0.75 > 0 (U = 2*u1z, ~43 N)
    for tmax, held in [(10.0, True), (1e6, False)]:
        for anti_windup in (1, 2):
            c = ctrl(thrust_max=tmax, anti_windup=anti_windup)
            c.set_inputs(5.0, -0.5, 5.0, 0.0, 0.0, 0.0, 0.0)
            first = c.step(0.0, 1e-3)
            assert first.raw == pytest.approx(2 * u1z, rel=1e-12)
            if held and anti_windup == 1:
                assert (c.m_hat, c.d_hat, c.held_steps) == (2.0, 0.0, 1)
            else:
                assert c.m_hat == pytest.approx(2.0 + 1e-3 * 9.8, rel=1e-12)
                assert c.d_hat == pytest.approx(-0.75e-3, rel=1e-12)
    # Below thrust_min = 50 with push > 0: the update lifts U toward the limit, so it integrates.
    c = ctrl(thrust_min=50.0)
    c.set_inputs(5.0, -0.5, 5.0, 0.0, 0.0, 0.0, 0.0)
    c.step(0.0, 1e-3)
    assert c.held_steps == 0 and c.m_hat > 2.0


def test_freeze_holds_the_super_twisting_integral() -> None:
    # e = 0, e' = -0.5: s = -0.5, U = 2*(9.8 + 1.25*0.5 + 3.5*sqrt(0.5)) ~ 25.8 N; I pushes U by -sign(s) > 0.
    for tmin, tmax, vz, held in [(0.0, 10.0, -0.5, True), (0.0, 10.0, 0.5, False),
                                 (30.0, 1e6, 0.5, True), (30.0, 1e6, -0.5, False)]:
        c = ctrl(law=2, thrust_min=tmin, thrust_max=tmax)
        c.set_inputs(5.0, vz, 5.0, 0.0, 0.0, 0.0, 0.0)
        out = c.step(0.0, 1e-3)
        assert out.saturated
        assert c.integral == (0.0 if held else 1e-3 * (1.0 if vz > 0 else -1.0)), (tmin, tmax, vz)


# ---------------------------------------------------------------- the observer (SPEC 2.i)
def test_observer_first_sample_is_the_measurement_and_initialize_samples_nothing() -> None:
    c = ReferenceController({})
    assert c.p["observer"] == 1
    c.set_inputs(4.9, 0.2, 5.0, 0.0, 0.0, 0.0, 0.0)
    out = c.initialize()
    assert (out.z_hat, out.vz_hat) == (4.9, 0.2) and not c.kalman.sampled
    c.set_inputs(4.95, 0.1, 5.0, 0.0, 0.0, 0.0, 0.0)
    out = c.step(0.0, 1e-3)
    assert (out.z_hat, out.vz_hat) == (4.95, 0.1)
    assert c.kalman.x == [4.95, 0.1, 0.0]
    assert c.kalman.P == [[1e-4, 0.0, 0.0], [0.0, 4e-4, 0.0], [0.0, 0.0, 1.0]]
    # a_prev from the thrust of this sample and the estimates it used (m_hat_start = 2, d_hat 0).
    assert c.kalman.a_prev == pytest.approx(out.thrust / 2.0 - G, rel=1e-15)
    assert c.kalman.h_prev == 1e-3


def test_observer_second_sample_by_hand() -> None:
    # sigma_z = sigma_vz = 0.1, q = 0, h = 0.1, a_prev = 1 from x = 0: the scalars of SPEC 2.i.
    k = ReferenceController({"sigma_z": 0.1, "sigma_vz": 0.1, "q_accel": 0.0, "q_bias": 0.0}).kalman
    k.sample(0.0, 0.0)
    k.a_prev, k.h_prev = 1.0, 0.1
    z_hat, vz_hat = k.sample(0.0, 0.0)
    # P- = [[0.010125, 0.0015, 0.005], [0.0015, 0.02, 0.1], [0.005, 0.1, 1]], x- = (0.005, 0.1, 0),
    # S = [[0.020125, 0.0015], [0.0015, 0.03]]; K = P-[:, :2] S^-1; x = x- + K (0 - x-).
    det = 0.020125 * 0.03 - 0.0015**2
    k00 = (0.010125 * 0.03 - 0.0015 * 0.0015) / det
    k01 = (0.0015 * 0.020125 - 0.010125 * 0.0015) / det
    k10 = (0.0015 * 0.03 - 0.02 * 0.0015) / det
    k11 = (0.02 * 0.020125 - 0.0015 * 0.0015) / det
    assert z_hat == pytest.approx(0.005 - k00 * 0.005 - k01 * 0.1, abs=1e-15)
    assert vz_hat == pytest.approx(0.1 - k10 * 0.005 - k11 * 0.1, abs=1e-15)
    assert k.P[0][0] == pytest.approx(0.010125 - k00 * 0.010125 - k01 * 0.0015, abs=1e-16)


def test_observer_tracks_a_commanded_acceleration_without_noise() -> None:
    # The command model is the truth: every innovation is zero and the estimates are exact.
    k = ReferenceController({}).kalman
    z0, v0, a, h = 5.0, 0.3, -1.25, 2e-3
    k.sample(z0, v0)
    for n in range(1, 500):
        k.a_prev, k.h_prev = a, h
        t = n * h
        z_hat, vz_hat = k.sample(z0 + v0 * t + a * t * t / 2, v0 + a * t)
        assert z_hat == pytest.approx(z0 + v0 * t + a * t * t / 2, abs=1e-12)
        assert vz_hat == pytest.approx(v0 + a * t, abs=1e-12)
    assert abs(k.x[2]) < 1e-10


def test_observer_switched_off_and_on_restarts() -> None:
    c = ReferenceController({})
    c.set_inputs(1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    c.initialize()
    for n in range(5):
        c.step(n * 1e-3, 1e-3)
    c.p["observer"] = 2
    c.set_inputs(1.5, 0.25, 1.0, 0.0, 0.0, 0.0, 0.0)
    out = c.step(5e-3, 1e-3)
    assert (out.z_hat, out.vz_hat, out.e) == (1.5, 0.25, 0.5)
    c.p["observer"] = 1
    c.set_inputs(1.75, -0.5, 1.0, 0.0, 0.0, 0.0, 0.0)
    out = c.step(6e-3, 1e-3)
    assert (out.z_hat, out.vz_hat) == (1.75, -0.5) and c.kalman.x == [1.75, -0.5, 0.0]
