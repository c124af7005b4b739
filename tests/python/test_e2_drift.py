"""E2 (SPEC 4, v2): ten minutes of hover under RTK noise, the bounds of the issue from SPEC 2.h's
figures, flown at 1 ms against the plant FMU (SPEC's figures are for 1 ms; at 10 ms the noise band
of m_hat is three times wider, std 0.05 kg instead of 0.016 kg, so its max over 60-600 s leaves the
0.1 kg bound although its mean stays within 0.03 kg of the mass: see the report).

- ``regressor=desired`` (v2's default): max |m_hat - m| over 60-600 s <= 0.1 kg (SPEC: within
  0.07 kg) and |d_hat| <= 0.2 N (SPEC: within 0.1 N);
- ``regressor=command`` (eq. 26 as printed): m_hat(600 s) >= 3.5 kg (SPEC: 3.98 kg): the drift of
  the paper's law is real, and this test keeps it visible.

The statistics are computed here from the record (not by hoverload.report.metrics).
"""

from __future__ import annotations

import numpy as np

from harness_flights import flight
from hoverload.scenarios import E2, E2_MASS


def _window(run, start: float, end: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    t = run.record["time"]
    return (t >= start) & (t < end)


def test_e2_is_the_spec_flight() -> None:
    assert E2.duration == 600.0 and E2.z_ref(0.0) == 5.0 and E2.load_events() == []
    assert abs(E2_MASS - 2.8) < 1e-12 and E2.plant["m_start"] == E2_MASS and E2.plant["z_start"] == 5.0
    assert E2.controller["m_hat_start"] == 2.0 and E2.controller["thrust_max"] == E2.plant["thrust_max"] == 56.0
    assert E2.plant["motor_tau"] == 0.02
    assert E2.noise is not None and (E2.noise.sigma_z, E2.noise.sigma_vz) == (0.01, 0.02)
    assert 1e-3 in E2.steps


def test_desired_regressor_holds_the_mass_under_noise() -> None:
    run = flight("fmu", "E2", "lrsmc", 1e-3, None)
    rec = run.record
    assert rec.size == 600_000 and run.noise_seed is not None
    w = _window(run, 60.0, 600.0)
    assert np.all(rec["mass"] == E2_MASS)
    m_err = float(np.max(np.abs(rec["m_hat"][w] - E2_MASS)))
    d_max = float(np.max(np.abs(rec["d_hat"][w])))
    assert m_err <= 0.1, f"max |m_hat - m| over 60-600 s = {m_err:.4f} kg"
    assert d_max <= 0.2, f"max |d_hat| over 60-600 s = {d_max:.4f} N"
    # the run was a hover at 5 m all along, never at a thrust limit after the first seconds
    assert float(np.max(np.abs(rec["z"][w] - 5.0))) < 0.02
    assert not np.any(rec["saturated"][w])


def test_command_regressor_drifts_up() -> None:
    # SPEC 2.h's drift is the raw noise reaching u_hat_1z: flown as v2 measured it, observer off
    # (SPEC 2.i's filter in front of the law takes most of that noise out of the regressor).
    run = flight("fmu", "E2", "lrsmc", 1e-3, "command", (("observer", 2),))
    rec = run.record
    m_600 = float(rec["m_hat"][-1])
    assert m_600 >= 3.5, f"m_hat(600 s) = {m_600:.4f} kg"
    # and it is a drift, not a transient: it rose between 300 and 600 s, d_hat with it (SPEC 2.d)
    k300 = int(np.searchsorted(rec["time"], 300.0))
    assert m_600 - float(rec["m_hat"][k300]) > 0.2
    assert float(rec["d_hat"][-1]) > float(rec["d_hat"][k300]) + 1.0


def test_report_section_gives_the_spec_figures(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from hoverload.report import estimator as ER
    from hoverload.report.metrics import compute_metrics
    from hoverload.report.figures import plot_drift, run_curves

    runs = [flight("fmu", "E2", "lrsmc", 1e-3, None), flight("fmu", "E2", "lrsmc", 1e-3, "command"),
            flight("fmu", "E2", "stsmc", 1e-3, None)]
    ms = {id(r): compute_metrics(r.record, r.scenario) for r in runs}
    pairs = ER.drift_pairs(runs, 1e-3)
    assert [r for _, r in pairs] == runs
    figure = tmp_path / "E2_drift_1ms.png"
    plot_drift(runs[0].scenario, [(label, run_curves(r)) for label, r in pairs], figure)
    assert figure.stat().st_size > 20_000
    blocks = ER.drift_blocks(runs, ms, {1e-3: figure})
    assert ("img", figure.name, "E2 at 1 ms: m_hat, d_hat and rms e, both regressors") in blocks
    (table,) = [b for b in blocks if b[0] == "table"]
    headers, rows = table[1], table[2]
    assert headers[2:5] == ["m_hat / d_hat at 60 s", "m_hat / d_hat at 300 s", "m_hat / d_hat at 600 s"]
    assert [r[0] for r in rows] == ["LR-SMC, regressor desired (v2)", "LR-SMC, regressor command (v1, eq. 26)", "ST-SMC"]
    # the 600 s cell is the last sample's m_hat / d_hat (independently: the record's last row)
    rec = runs[1].record
    assert rows[1][4].startswith(f"{rec['m_hat'][-1]:.4g} kg / {rec['d_hat'][-1]:.3g} N (10 s mean ")
    last10 = rec["time"] >= 590.0 - 1e-9
    assert f"10 s mean {np.mean(rec['m_hat'][last10]):.4g} kg" in rows[1][4]
    e = rec["z"][rec["time"] >= 60.0] - 5.0
    assert rows[1][-1] == f"{np.sqrt(np.mean(e**2)) * 1e3:.3g} mm"
