"""The campaign without a cluster (issue 10, point 7): design, metrics and verdicts, the schema.

Synthetic records are built here with known errors; the expected metrics are computed from their
closed forms (not from the code under test).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hoverload.campaign.design import FACTOR_NAMES, point_seed
from hoverload.campaign.report import hold_rates, v3_beside_v2, wilson
from hoverload.campaign.schema import BUILTIN_DIR, CampaignError, check_against_fmus, load, parse
from hoverload.campaign.verdicts import metrics, verdicts
from hoverload.master import RECORD_DTYPE

ENVELOPE_TEXT = (BUILTIN_DIR / "envelope.toml").read_text()


# ---------------------------------------------------------------- the design
def test_envelope_and_quick_are_spec_7() -> None:
    env, quick = load("envelope"), load("quick")
    assert env.points >= 2000 and env.laws == ("lrsmc", "stsmc")
    assert env.observers == quick.observers == ("kalman", "off")  # SPEC 7, v3: every point flown by both
    assert [(s.x, s.y, s.n) for s in env.slices] == [("payload_ratio", "margin", 15), ("noise", "step", 15)]
    assert [(s.x, s.y, s.n) for s in quick.slices] == [("payload_ratio", "margin", 5), ("noise", "step", 5)]
    assert len(env) == 2 * 2 * (2048 + 15 * 15 + 15 * 5) and len(quick) == 2 * 2 * (64 + 5 * 5 + 5 * 5)
    assert env.factors["step"].values == (0.001, 0.002, 0.005, 0.01, 0.02)
    assert (env.factors["m0"].lo, env.factors["m0"].hi, env.factors["margin"].lo, env.factors["margin"].hi) == (1.0, 4.0, 1.15, 3.0)
    assert env.base["m0"] == 1.8 and env.base["payload_ratio"] * 1.8 == pytest.approx(1.0, rel=1e-15)
    assert env.base["noise"] == 1.0 and env.base["step"] == 0.001 and env.base["d_amplitude_ratio"] == 0.0


def test_the_design_is_reproducible_and_quick_is_a_prefix_of_envelope() -> None:
    env, quick = load("envelope").runs(), load("quick").runs()
    assert load("envelope").runs() == env  # reproducible
    q_sobol = [r for r in quick if r.group == "sobol"]
    assert len(q_sobol) == 256 and q_sobol == env[:256]  # same indices, factors, seeds
    assert [r.index for r in env] == list(range(len(env)))
    for r in env[:8192]:  # every Sobol point inside its ranges, both laws at the same point and noise
        f = load("envelope").factors
        assert all(f[n].values and r.values[n] in f[n].values or f[n].lo <= r.values[n] <= f[n].hi for n in FACTOR_NAMES)
    # run (p * 2 + law) * 2 + observer: the four runs of a point share its factors and its noise
    first = env[:4]
    assert [(r.point, r.law, r.observer) for r in first] == [(0, "lrsmc", "kalman"), (0, "lrsmc", "off"),
                                                             (0, "stsmc", "kalman"), (0, "stsmc", "off")]
    assert all(r.values == env[0].values and r.seed == env[0].seed for r in first) and env[4].point == 1
    assert len({r.seed for r in env}) == len(env) // 4  # one seed per point, none shared
    assert env[0].seed == point_seed(20261215, 0)
    steps = {r.values["step"] for r in env[:8192]}
    assert steps == {0.001, 0.002, 0.005, 0.01, 0.02}
    other = parse(ENVELOPE_TEXT.replace("seed = 20261215", "seed = 1"), "x").runs()
    assert other[0].values != env[0].values  # the seed is the design's


def test_slices_are_grids_at_the_base_point() -> None:
    quick = load("quick")
    pm = [r for r in quick.runs() if r.group == "payload_margin" and r.law == "lrsmc" and r.observer == "kalman"]
    assert len(pm) == 25
    assert sorted({r.values["payload_ratio"] for r in pm}) == pytest.approx(list(np.linspace(0.1, 1.0, 5)))
    assert sorted({r.values["margin"] for r in pm}) == pytest.approx(list(np.linspace(1.15, 3.0, 5)))
    for r in pm:
        assert r.values["m0"] == 1.8 and r.values["motor_tau"] == 0.02 and r.values["noise"] == 1.0 and r.values["step"] == 0.001
    ns = [r for r in quick.runs() if r.group == "noise_step" and r.law == "stsmc" and r.observer == "off"]
    assert len(ns) == 25 and {r.values["step"] for r in ns} == {0.001, 0.002, 0.005, 0.01, 0.02}


# ---------------------------------------------------------------- metrics and verdicts on synthetic records
def test_batches_fly_every_run_once_the_costliest_first_and_end_short() -> None:
    from hoverload.campaign.engine import MAX_BATCH_RUNS, MIN_BATCH_STEPS, cost, make_batches, run_cost

    quick = load("quick")
    runs = quick.runs()
    assert run_cost(runs[0]) == 45.0 / runs[0].values["step"] + 2000.0  # 45 s of mission at its step, plus a run's set-up
    for workers in (1, 2, 3):
        batches = make_batches(quick, runs, "c", "p", workers)
        assert sorted(s.index for b in batches for s in b.specs) == list(range(len(quick)))  # each run once
        assert all(list(b.specs) == sorted(b.specs, key=lambda s: s.index) and len(b.specs) <= MAX_BATCH_RUNS for b in batches)
        per_batch = [[run_cost(s) for s in b.specs] for b in batches]
        assert all(min(a) >= max(b) for a, b in zip(per_batch, per_batch[1:]))  # the costliest runs first
        assert cost(batches[0]) > 10 * cost(batches[-1])  # long batches first, short ones last
        assert all(cost(b) >= MIN_BATCH_STEPS or b is batches[-1] for b in batches)
        assert cost(batches[-1]) <= MIN_BATCH_STEPS + max(run_cost(s) for s in runs)
    fixed = make_batches(quick, runs[:10], "c", "p", 2, size=3)
    assert [len(b.specs) for b in fixed] == [3, 3, 3, 1] and sorted(s.index for b in fixed for s in b.specs) == list(range(10))


def test_the_progress_bar_counts_runs_and_scales_the_time_left_by_the_work_left() -> None:
    import io
    import time

    from hoverload.campaign.progress import CampaignProgress

    out = io.StringIO()
    bar = CampaignProgress(10, done=2, stream=out, work=100.0)  # a resume: 2 runs stored, 8 to fly
    bar.t0 = time.perf_counter() - 7.0
    bar.update(1, 1, 70.0)  # one costly run (70 % of the work) in 7 s: 3 s left, not 7 x 7 = 49 s
    line = out.getvalue().splitlines()[-1]
    assert "3/10 runs" in line and "ETA 3s" in line and "1 failed/diverged" in line
    assert 0.13 < bar.rate < 0.15  # runs of this session per second
    plain = CampaignProgress(4, stream=io.StringIO())  # no work known: by the runs left
    plain.t0 = time.perf_counter() - 10.0
    plain.update(1)
    assert "ETA 30s" in plain.line()


def test_the_watch_finds_what_the_exact_check_finds() -> None:
    from hoverload.campaign.mission import _WATCHED, _Z, _first_bad, diverged
    from hoverload.master import RECORD_FIELDS

    rng = np.random.default_rng(7)
    base = rng.normal(0.0, 3.0, (500, len(RECORD_FIELDS)))
    base[:, 0] = np.arange(500) * 1e-3
    cases = {"calm": base.copy()}
    for name, col, value in (("nan", _WATCHED[3], math.nan), ("inf", _WATCHED[-1], math.inf), ("-inf", _Z, -math.inf),
                             ("high", _Z, 100.5), ("low", _Z, -250.0), ("at the limit", _Z, 100.0)):
        cases[name] = base.copy()
        cases[name][321, col] = value
    cases["overflowing sum"] = base.copy()
    cases["overflowing sum"][10:20, _WATCHED[4]] = 1.7e308  # finite: the fast sum overflows, the exact check decides
    for name, rows in cases.items():
        k = _first_bad(rows)
        message = diverged(rows)
        assert (message is None) == (k is None), name
        if k is not None:
            assert message is not None and f"t = {rows[k, 0]:.9g} s" in message, name
    assert diverged(cases["calm"]) is None and diverged(cases["at the limit"]) is None
    assert diverged(cases["overflowing sum"]) is None and "|z| = 250 m > 100 m at t = 0.321 s" in str(diverged(cases["low"]))


def _record(law_mass_bias: float = 0.05, tau: float = 1.0, amp: float = 0.25) -> np.ndarray:
    """45 s at 10 ms: z = 5 + amp*exp(-(t - 15)/tau) after the pick-up and -amp*... after the release;
    m_hat = (1 + bias) * mass; thrust = 20 + sin(2 pi t) (std 1/sqrt(2) over whole periods)."""
    t = np.arange(4500) * 0.01
    rec = np.zeros(t.size, dtype=RECORD_DTYPE)
    rec["time"], rec["step"], rec["z_ref"] = t, 0.01, 5.0
    z = np.full(t.size, 5.0)
    z[t < 3.0] = 5.0 * t[t < 3.0] / 3.0  # the climb: large errors before 15 s count for nothing
    up, down = (t >= 15.0) & (t < 30.0), t >= 30.0
    z[up] += amp * np.exp(-(t[up] - 15.0) / tau)
    z[down] -= 2 * amp * np.exp(-(t[down] - 30.0) / tau)
    rec["z"] = z
    rec["mass"] = np.where(up, 2.5, 2.0)
    rec["m_hat"] = rec["mass"] * (1.0 + law_mass_bias)
    rec["thrust"] = 20.0 + np.sin(2 * np.pi * t)
    rec["saturated"] = t < 0.9
    return rec


def test_metrics_on_a_synthetic_record() -> None:
    m = metrics(_record(), "lrsmc")
    assert m["peak_e_pickup"] == pytest.approx(0.25, rel=1e-12)
    assert m["peak_e_release"] == pytest.approx(0.5, rel=1e-12)
    # back within 0.1 m: amp*exp(-T/tau) <= 0.1 from T = ln(2.5) (pick-up) and ln(5) (release), on the 10 ms grid
    assert m["back_pickup"] == pytest.approx(math.ceil(math.log(2.5) / 0.01) * 0.01, abs=1e-9)
    assert m["back_release"] == pytest.approx(math.ceil(math.log(5.0) / 0.01) * 0.01, abs=1e-9)
    assert m["mass_error"] == pytest.approx(0.05, rel=1e-12)
    assert m["saturated_fraction"] == pytest.approx(90 / 4500, rel=1e-12)
    for j in (1, 2, 3):
        assert m[f"thrust_std_{j}"] == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    assert math.isnan(metrics(_record(), "stsmc")["mass_error"])


def test_never_back_and_never_left() -> None:
    slow = metrics(_record(tau=1e6), "lrsmc")  # decays by nothing in 15 s
    assert slow["back_pickup"] == math.inf and slow["back_release"] == math.inf
    calm = metrics(_record(amp=0.05), "lrsmc")  # never leaves the 0.1 m band
    assert calm["back_pickup"] == 0.0 and calm["back_release"] == 0.0


def _row(**kw: object) -> dict[str, object]:
    row: dict[str, object] = {"status": "ok", "law": "lrsmc", "peak_e_pickup": 0.1, "peak_e_release": 0.1,
                              "back_pickup": 1.0, "back_release": 1.0, "mass_error": 0.01,
                              "chatter_1": 0.02, "chatter_2": 0.01, "chatter_3": 0.03}
    row.update(kw)
    return row


def test_the_holds_rule() -> None:
    def v(a: bool, m: bool | None, s: bool, h: bool) -> dict[str, bool | None]:
        return {"altitude_holds": a, "mass_holds": m, "thrust_smooth": s, "holds": h}

    assert verdicts(_row()) == v(True, True, True, True)
    assert verdicts(_row(peak_e_pickup=0.3, peak_e_release=0.5, back_pickup=5.0, back_release=5.0, mass_error=0.1,
                         chatter_1=0.05, chatter_2=0.05, chatter_3=0.05))["holds"]
    for change in ({"peak_e_pickup": 0.30000001}, {"peak_e_release": 0.50000001}, {"back_pickup": 5.001},
                   {"back_release": math.inf}):
        assert verdicts(_row(**change)) == v(False, True, True, False)
    assert verdicts(_row(mass_error=0.1000001)) == v(True, False, True, False)
    assert verdicts(_row(law="stsmc", mass_error=math.nan)) == v(True, None, True, True)
    for k in (1, 2, 3):  # thrust smooth: <= 5 % in every segment, both laws; a NaN chatter is not smooth
        for law, mass in (("lrsmc", True), ("stsmc", None)):
            extra = {"mass_error": math.nan} if law == "stsmc" else {}
            assert verdicts(_row(law=law, **{f"chatter_{k}": 0.0500001}, **extra)) == v(True, mass, False, False)
            assert verdicts(_row(law=law, **{f"chatter_{k}": math.nan}, **extra)) == v(True, mass, False, False)
    for status in ("diverged", "fmi2Discard", "fmi2Error", "failed"):
        nan = dict.fromkeys(("peak_e_pickup", "peak_e_release", "back_pickup", "back_release", "mass_error",
                             "chatter_1", "chatter_2", "chatter_3"), math.nan)
        assert verdicts(_row(status=status, **nan)) == v(False, False, False, False)
        assert verdicts(_row(status=status, law="stsmc", **nan))["mass_holds"] is None


def test_chatter_of_each_segment_is_spec_5s() -> None:
    """The rows' chatter_1..3 are SPEC 5's chatter of each mission segment (hoverload.report.metrics, tested
    against an analytic case and a brute force in test_chatter.py), and the smooth verdict follows them."""
    from hoverload.report.metrics import chatter

    rec = _record()
    t = rec["time"]
    k = np.arange(t.size)
    rec["thrust"] = 20.0 + np.where(t < 15.0, 0.2, np.where(t < 30.0, 1.5, 0.4)) * np.where(k % 2 == 0, 1.0, -1.0)
    m = metrics(rec, "lrsmc")
    for j, (a, b) in enumerate(((0.0, 15.0), (15.0, 30.0), (30.0, 45.0)), 1):
        assert m[f"chatter_{j}"] == chatter(t, rec["thrust"], a, b).relative
    # an alternating +-A about 20 N at 10 ms: of the 11 samples within +-0.05 s, 6 (odd offsets) have the
    # other sign, so the centred mean is -+A/11 and the rms A*(1 + 1/11); the segment's mean is 20 N
    assert m["chatter_2"] == pytest.approx(1.5 * (1 + 1 / 11) / 20.0, rel=1e-9)
    row = _row(**{f"chatter_{j}": m[f"chatter_{j}"] for j in (1, 2, 3)})
    assert verdicts(row)["thrust_smooth"] is False and m["chatter_1"] < 0.05 and m["chatter_3"] < 0.05


def test_wilson_interval() -> None:
    # closed form checked against the textbook value for 8/10 (0.4902, 0.9433)
    lo, hi = wilson(8, 10)
    assert (round(lo, 4), round(hi, 4)) == (0.4902, 0.9433)
    assert wilson(0, 5)[0] == 0.0 and wilson(5, 5)[1] == 1.0 and math.isnan(wilson(0, 0)[0])
    cols = {"index": np.arange(6), "law": np.array(["lrsmc"] * 3 + ["stsmc"] * 3, dtype=object),
            "observer": np.array(["kalman", "kalman", "off"] * 2, dtype=object),
            "altitude_holds": np.array([True, False, True, True, True, False]),
            "mass_holds": np.array([True, True, False, None, None, None], dtype=object),
            "thrust_smooth": np.array([True, True, False, False, True, True]),
            "holds": np.array([True, False, False, False, True, False])}
    rates = hold_rates(cols)
    got = {(r["law"], r["observer"], r["verdict"]): (r["holds"], r["n"]) for r in rates}
    assert got == {("lrsmc", "kalman", "altitude"): (1, 2), ("lrsmc", "kalman", "mass"): (2, 2),
                   ("lrsmc", "kalman", "smooth"): (2, 2), ("lrsmc", "kalman", "holds"): (1, 2),
                   ("lrsmc", "off", "altitude"): (1, 1), ("lrsmc", "off", "mass"): (0, 1),
                   ("lrsmc", "off", "smooth"): (0, 1), ("lrsmc", "off", "holds"): (0, 1),
                   ("stsmc", "kalman", "altitude"): (2, 2), ("stsmc", "kalman", "smooth"): (1, 2),
                   ("stsmc", "kalman", "holds"): (1, 2), ("stsmc", "off", "altitude"): (0, 1),
                   ("stsmc", "off", "smooth"): (1, 1), ("stsmc", "off", "holds"): (0, 1)}
    beside = {(d["law"], d["verdict"]): d["difference"] for d in v3_beside_v2(rates)}
    assert beside[("lrsmc", "altitude")] == 0.5 - 1.0 and beside[("stsmc", "smooth")] == 0.5 - 1.0
    assert ("stsmc", "mass") not in beside


def test_paired_losses_count_points_where_one_setting_holds_and_the_other_not() -> None:
    from hoverload.campaign.report import paired_losses

    n = 6  # points 0-5, lrsmc only, each flown kalman then off
    point = np.repeat(np.arange(n), 2)
    observer = np.array(["kalman", "off"] * n, dtype=object)
    alt_on = np.array([1, 1, 0, 0, 1, 0], bool)   # v3
    alt_off = np.array([1, 0, 1, 1, 1, 0], bool)  # v2: v3 loses points 2 and 3, gains point 1
    cols = {"index": np.arange(2 * n), "point": point, "law": np.full(2 * n, "lrsmc", dtype=object), "observer": observer,
            "altitude_holds": np.ravel(np.column_stack([alt_on, alt_off])),
            "mass_holds": np.ones(2 * n, bool), "thrust_smooth": np.ones(2 * n, bool), "holds": np.ones(2 * n, bool)}
    for f in FACTOR_NAMES:
        cols[f] = np.zeros(2 * n)
    cols["noise"] = np.repeat(np.array([0.0, 0.0, 2.0, 2.0, 0.0, 2.0]), 2)  # the losses are at noise 2
    got = {d["verdict"]: d for d in paired_losses(cols, np.ones(2 * n, bool))}
    assert (got["altitude"]["points"], got["altitude"]["lost"], got["altitude"]["gained"]) == (6, 2, 1)
    assert got["altitude"]["where"][0] == ("noise", "2", 2, 3)  # the bin that loses most on balance first
    assert (got["mass"]["lost"], got["mass"]["gained"], got["mass"]["where"]) == (0, 0, [])


# ---------------------------------------------------------------- the schema
@pytest.mark.parametrize(("edit", "key", "allowed"), [
    (("seed = 20261215", "seed = 20261215\ncolour = 3"), "colour: unknown key", "allowed: name, description"),
    (("m0 = [1.0, 4.0]", "m0 = [1.0, 4.0]\nmass = 3"), "factors.mass: unknown key", "allowed: m0"),
    (("margin = [1.15, 3.0]", "margin = [0.0, 3.0]"), "factors.margin: 0.0 is out of range", "margin > 0"),
    (("motor_tau = [0.0, 0.05]", "motor_tau = [-0.01, 0.05]"), "factors.motor_tau", "motor_tau >= 0"),
    (("m0 = [1.0, 4.0]", "m0 = [4.0, 1.0]"), "factors.m0: lo 4.0 > hi 1.0", "lo <= hi"),
    (("0.001, 0.002, 0.005", "0.0, 0.002, 0.005"), "factors.step: 0.0 is out of range", "step > 0"),
    (("0.001, 0.002, 0.005", "-0.001, 0.002, 0.005"), "factors.step", "step > 0"),
    (("0.001, 0.002, 0.005", "0.007, 0.002, 0.005"), "factors.step: 0.007 s does not divide 15 s", "dividing 15 s"),
    (('step = { values = [0.001, 0.002, 0.005, 0.01, 0.02] }', "step = [0.001, 0.02]"), "factors.step: the step is discrete", "{values"),
    (("noise = [0.0, 2.0]", 'noise = "loud"'), "factors.noise: 'loud' is not a finite number", "noise >= 0"),
    (("points = 2048", "points = -1"), "points: -1 is not an integer >= 0", "an integer >= 0"),
    (('laws = ["lrsmc", "stsmc"]', 'laws = ["pid"]'), "laws", "lrsmc, stsmc"),
    (('observers = ["kalman", "off"]', 'observers = ["luenberger"]'), "observers", "kalman, off"),
    (('observers = ["kalman", "off"]', 'observers = ["off", "off"]'), "observers", "distinct observer settings"),
    (("[base]", "[controller]\nobserver = 2\n\n[base]"), "controller.observer: set by the mission", "any other parameter"),
    (("m0 = 1.8\n", ""), "base.m0", "m0 > 0"),
    (('x = "noise"', 'x = "volume"'), "slices[1].x: 'volume' is not a factor", "m0, payload_ratio"),
    (("n = 15\n\n[[slices]]", "n = 1\n\n[[slices]]"), "slices[0].n: 1 is not an integer >= 2", "an integer >= 2"),
    (("[base]", "[controller]\nm_hat_start = 3.0\n\n[base]"), "controller.m_hat_start: set by the mission", "any other parameter"),
])
def test_bad_files_are_refused_naming_file_key_and_what_is_allowed(tmp_path: Path, edit: tuple[str, str], key: str,
                                                                    allowed: str) -> None:
    old, new = edit
    assert old in ENVELOPE_TEXT
    path = tmp_path / "mine.toml"
    path.write_text(ENVELOPE_TEXT.replace(old, new, 1))
    with pytest.raises(CampaignError) as err:
        load(path)
    text = str(err.value)
    assert text.startswith(f"{path}: ") and key in text and allowed in text, text


def test_a_good_user_file_and_a_missing_one(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(ENVELOPE_TEXT.replace('name = "envelope"', 'name = "mine"').replace("points = 2048", "points = 8"))
    mine = load(path)
    assert mine.name == "mine" and mine.source == str(path) and len(mine) == 2 * 2 * (8 + 225 + 75)
    assert mine.runs()[:32] == load("envelope").runs()[:32]
    one = parse(path.read_text().replace('observers = ["kalman", "off"]', ""), "one.toml")
    assert one.observers == ("kalman",) and len(one) == 2 * (8 + 225 + 75)  # default: SPEC v3's observer only
    assert [r.index for r in one.runs()[:4]] == [0, 1, 2, 3] and one.runs()[1].law == "stsmc"
    with pytest.raises(CampaignError, match="no such campaign file, and not a built-in campaign"):
        load(tmp_path / "absent.toml")
    with pytest.raises(CampaignError, match="not valid TOML"):
        parse("name = ", "bad.toml")


def test_fmu_ranges_are_checked_before_anything_runs(controller_fmu: Path, plant_fmu: Path, tmp_path: Path) -> None:
    from fmpy import read_model_description

    ctrl, plant = read_model_description(str(controller_fmu)), read_model_description(str(plant_fmu))
    check_against_fmus(load("envelope"), ctrl, plant)  # the built-in ones pass
    cases = [
        ("[base]", "[plant]\nkd_z = -1.0\n\n[base]", "plant.kd_z: -1.0 is out of range; allowed: [0, inf]"),
        ("[base]", "[plant]\nwings = 2\n\n[base]", "plant.wings: not a parameter of the plant FMU"),
        ("[base]", "[controller]\ncos_tilt_min = 2.0\n\n[base]", "controller.cos_tilt_min: 2.0 is out of range; allowed: [0.001, 1]"),
        ("m0 = [1.0, 4.0]", "m0 = [1e-7, 4.0]", "factors: gives the controller FMU's m_hat_start = "),
    ]
    for old, new, expected in cases:
        campaign = parse(ENVELOPE_TEXT.replace(old, new, 1), "mine.toml", source="mine.toml")
        with pytest.raises(CampaignError) as err:
            check_against_fmus(campaign, ctrl, plant)
        assert str(err.value).startswith("mine.toml: ") and expected in str(err.value), str(err.value)
    # a v2 controller (no observer parameter) cannot fly a campaign: every run sets its observer
    import types

    v2 = types.SimpleNamespace(modelVariables=[v for v in ctrl.modelVariables if v.name != "observer"])
    with pytest.raises(CampaignError, match="the controller FMU has no parameter observer"):
        check_against_fmus(load("quick"), v2, plant)
