"""The pure-Python plant (hoverload.plant) against hand-worked solutions."""

from __future__ import annotations

import math

import pytest

from hoverload.plant import PlantParameters, QuadrotorPlant


def fly(plant: QuadrotorPlant, thrust: float, duration: float, h: float) -> None:
    n = int(round(duration / h))
    for k in range(n):
        plant.advance(k * h, (k + 1) * h, thrust)


def test_defaults_match_spec() -> None:
    p = PlantParameters()
    assert (p.m_start, p.kd_z, p.g, p.thrust_max, p.internal_step, p.ground) == (2.0, 0.010, 9.8, 1e6, 1e-3, True)


def test_free_fall_without_drag_is_exact() -> None:
    # z = z0 - g t^2/2, vz = -g t: RK4 integrates a constant acceleration exactly.
    plant = QuadrotorPlant({"z_start": 100.0, "kd_z": 0.0, "ground": False})
    fly(plant, 0.0, 3.0, 0.01)
    assert plant.z == pytest.approx(100.0 - 9.8 * 3.0**2 / 2, abs=1e-9)
    assert plant.vz == pytest.approx(-9.8 * 3.0, abs=1e-9)


def test_exact_hover_stays_put() -> None:
    plant = QuadrotorPlant({"z_start": 5.0})
    fly(plant, 2.0 * 9.8, 1.0, 1e-3)
    assert plant.z == 5.0 and plant.vz == 0.0


def test_drag_decay_uses_equal_substeps() -> None:
    # thrust = m g: vz' = -kd vz / m, vz = v0 exp(-kd t / m).  A 2.5 ms step is 3 sub-steps.
    kd, m, v0 = 4.0, 2.0, 3.0
    plant = QuadrotorPlant({"z_start": 10.0, "vz_start": v0, "kd_z": kd, "ground": False})
    plant.advance(0.0, 0.0025, m * 9.8)
    assert plant.last_substeps == 3
    fly_to = 0.5
    k = 1
    while (k + 1) * 0.0025 <= fly_to + 1e-12:
        plant.advance(k * 0.0025, (k + 1) * 0.0025, m * 9.8)
        k += 1
    t = k * 0.0025
    assert plant.vz == pytest.approx(v0 * math.exp(-kd * t / m), rel=1e-11)
    assert plant.z == pytest.approx(10.0 + v0 * m / kd * (1 - math.exp(-kd * t / m)), rel=1e-11)
    # The same with one sub-step per 2.5 ms step is visibly less accurate: the test can tell.
    coarse = QuadrotorPlant({"z_start": 10.0, "vz_start": v0, "kd_z": kd, "ground": False, "internal_step": 0.0025})
    for j in range(k):
        coarse.advance(j * 0.0025, (j + 1) * 0.0025, m * 9.8)
    assert coarse.last_substeps == 1
    assert abs(coarse.vz - v0 * math.exp(-kd * t / m)) > 10 * abs(plant.vz - v0 * math.exp(-kd * t / m))


def test_mass_changes_exactly_at_event_inside_a_step() -> None:
    # No drag, constant thrust 30 N; 2 kg until 0.0105 s, then 3 kg: piecewise-constant
    # acceleration, integrated exactly only if the step is split at the event.
    thrust, te = 30.0, 0.0105
    plant = QuadrotorPlant(
        {"z_start": 1.0, "kd_z": 0.0, "ground": False, "load_time_1": te, "load_delta_1": 1.0}
    )
    fly(plant, thrust, 0.02, 0.01)
    a1 = thrust / 2.0 - 9.8
    a2 = thrust / 3.0 - 9.8
    z_e = 1.0 + a1 * te**2 / 2
    v_e = a1 * te
    dt = 0.02 - te
    assert plant.vz == pytest.approx(v_e + a2 * dt, abs=1e-12)
    assert plant.z == pytest.approx(z_e + v_e * dt + a2 * dt**2 / 2, abs=1e-12)
    assert plant.mass(te - 1e-6) == 2.0 and plant.mass(te) == 3.0


def test_event_on_a_communication_point_applies_from_that_point() -> None:
    plant = QuadrotorPlant({"z_start": 5.0, "load_time_1": 20.0, "load_delta_1": 1.0})
    assert plant.mass(20000 * 0.001) == 3.0
    assert plant.mass(19999 * 0.001) == 2.0
    # hover thrust of 2 kg, from t = 19.999: the first step is still at 2 kg.
    plant.t = 19999 * 0.001
    plant.advance(19999 * 0.001, 20000 * 0.001, 2.0 * 9.8)
    assert plant.z == 5.0 and plant.vz == 0.0
    plant.advance(20000 * 0.001, 20001 * 0.001, 2.0 * 9.8)
    assert plant.vz < 0.0


def test_disturbance_is_evaluated_at_rk4_stages() -> None:
    # thrust = m g, no drag, d = A sin(w t): z'' = A/m sin(w t),
    # z = z0 + A/m (t/w - sin(w t)/w^2), vz = A/(m w) (1 - cos(w t)).
    amp, w, m = 3.0, 1.0, 2.0
    plant = QuadrotorPlant(
        {"z_start": 5.0, "kd_z": 0.0, "ground": False, "d_amplitude": amp, "d_omega": w}
    )
    fly(plant, m * 9.8, 2.0, 0.01)
    t = 2.0
    assert plant.vz == pytest.approx(amp / (m * w) * (1 - math.cos(w * t)), abs=1e-9)
    assert plant.z == pytest.approx(5.0 + amp / m * (t / w - math.sin(w * t) / w**2), abs=1e-9)
    assert plant.disturbance(t) == pytest.approx(amp * math.sin(w * t))


def test_disturbance_bias_phase_and_d_ext() -> None:
    plant = QuadrotorPlant({"d_bias": 0.5, "d_amplitude": 2.0, "d_omega": 3.0, "d_phase": 0.25})
    plant.d_ext = -1.5
    assert plant.disturbance(0.7) == pytest.approx(0.5 + 2.0 * math.sin(3.0 * 0.7 + 0.25) - 1.5)


def test_thrust_is_clamped() -> None:
    plant = QuadrotorPlant({"z_start": 5.0, "kd_z": 0.0, "ground": False, "thrust_max": 25.0})
    plant.advance(0.0, 0.1, 100.0)
    assert plant.vz == pytest.approx((25.0 / 2.0 - 9.8) * 0.1, abs=1e-12)
    low = QuadrotorPlant({"z_start": 5.0, "kd_z": 0.0, "ground": False})
    low.advance(0.0, 0.1, -50.0)
    assert low.vz == pytest.approx(-9.8 * 0.1, abs=1e-12)


def test_ground_holds_a_vehicle_that_cannot_lift() -> None:
    plant = QuadrotorPlant({"z_start": 0.0})
    fly(plant, 19.0, 1.0, 1e-3)  # below the 19.6 N weight
    assert plant.z == 0.0 and plant.vz == 0.0


def test_ground_lets_a_vehicle_take_off() -> None:
    plant = QuadrotorPlant({"z_start": 0.0, "kd_z": 0.0})
    fly(plant, 30.0, 0.5, 1e-3)
    a = 30.0 / 2.0 - 9.8
    assert plant.z == pytest.approx(a * 0.25 / 2, abs=1e-9)


def test_ground_is_never_crossed_on_landing() -> None:
    plant = QuadrotorPlant({"z_start": 1.0})
    n = 2000
    lowest = math.inf
    for k in range(n):
        plant.advance(k * 1e-3, (k + 1) * 1e-3, 0.0)
        lowest = min(lowest, plant.z)
    assert lowest == 0.0
    assert plant.z == 0.0 and plant.vz == 0.0


def test_without_ground_the_vehicle_falls_through() -> None:
    plant = QuadrotorPlant({"z_start": 0.0, "ground": False})
    fly(plant, 0.0, 0.1, 1e-3)
    assert plant.z < 0.0


def test_tilt_reduces_vertical_thrust() -> None:
    plant = QuadrotorPlant({"z_start": 5.0, "kd_z": 0.0, "ground": False, "phi_start": 0.3, "theta_start": 0.2})
    plant.advance(0.0, 0.01, 40.0)
    a = 40.0 * math.cos(0.3) * math.cos(0.2) / 2.0 - 9.8
    assert plant.vz == pytest.approx(a * 0.01, abs=1e-12)


def test_unknown_parameter_is_rejected() -> None:
    with pytest.raises(KeyError, match="m_strat"):
        QuadrotorPlant({"m_strat": 2.0})


def test_advance_must_start_at_the_plant_time() -> None:
    plant = QuadrotorPlant()
    with pytest.raises(ValueError):
        plant.advance(1.0, 1.001, 0.0)
