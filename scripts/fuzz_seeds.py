#!/usr/bin/env python3
"""Write the seed corpus of the FMI fuzz targets: fuzz/corpus/<target>/seed-<name>.

Each seed is a meaningful call sequence in the byte format of fuzz/src/lib.rs (opcode byte, then
its operands): a normal life cycle, an S2-like closed-loop run with a payload change, state round
trips, reset and rerun, error paths. libFuzzer mutates from these, so it starts deep in the state
machine instead of having to discover fmi2Instantiate's GUID on its own.

Value references are read from modelDescription/<Model>.xml (the Probe has none committed; its
table is fixed in src/models/probe.rs).

    python3 scripts/fuzz_seeds.py            # (re)write fuzz/corpus/
"""

from __future__ import annotations

import struct
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Opcodes: the order of `enum Op` in fuzz/src/lib.rs.
(INSTANTIATE, FREE, SETUP, ENTER_INIT, EXIT_INIT, TERMINATE, RESET, DEBUG_LOGGING, SET_REAL,
 GET_REAL, SET_INTEGER, GET_INTEGER, SET_BOOLEAN, GET_BOOLEAN, SET_STRING, GET_STRING, DO_STEP,
 GET_STATE, SET_STATE, FREE_STATE, SERIALIZE, DESERIALIZE, STATUS, UNSUPPORTED, RUN, FOREIGN,
 ROUND_TRIP, REENTER, PLATFORM) = range(29)


def real(x: float) -> bytes:
    """An f64 operand: mode 0 = raw bits (little-endian)."""
    return bytes([0]) + struct.pack("<d", x)


def integer(x: int) -> bytes:
    """An i32 operand: mode 0 = raw (little-endian)."""
    return bytes([0]) + struct.pack("<i", x)


def boolean(b: bool) -> bytes:
    return bytes([1 if b else 0])


def vr(r: int) -> bytes:
    """A value reference operand: mode 200 = `byte % (nvars + 2)`, i.e. the vr itself."""
    assert 0 <= r < 256
    return bytes([200, r])


class Seq:
    def __init__(self) -> None:
        self.b = bytearray()

    def raw(self, *parts: bytes | int) -> "Seq":
        for p in parts:
            self.b += bytes([p]) if isinstance(p, int) else p
        return self

    def instantiate(self, slot=0, logging=True, guid_mode=0, name_mode=0, res_mode=0, flags=0):
        return self.raw(INSTANTIATE, slot, flags, name_mode, guid_mode, res_mode, 0,
                        boolean(logging), boolean(False))

    def free(self, slot=0):
        return self.raw(FREE, slot)

    def setup(self, slot=0, start=0.0, stop=None):
        s = self.raw(SETUP, slot, boolean(False), real(0.0))
        s.raw(0) if start == 0.0 else s.raw(200, real(start))
        return s.raw(boolean(stop is not None), real(stop if stop is not None else 0.0))

    def enter(self, slot=0):
        return self.raw(ENTER_INIT, slot)

    def exit(self, slot=0):
        return self.raw(EXIT_INIT, slot)

    def terminate(self, slot=0):
        return self.raw(TERMINATE, slot)

    def reset(self, slot=0):
        return self.raw(RESET, slot)

    def debug_logging(self, slot=0, on=True, idx=()):
        s = self.raw(DEBUG_LOGGING, slot, boolean(on), len(idx))
        if idx:
            s.raw(0)  # not a NULL array
        return s.raw(*idx)

    def set_real(self, pairs, slot=0):
        s = self.raw(SET_REAL, slot, len(pairs), 0)
        for r, _ in pairs:
            s.raw(vr(r))
        for _, x in pairs:
            s.raw(real(x))
        return s

    def get_real(self, vrs, slot=0):
        s = self.raw(GET_REAL, slot, len(vrs), 0)
        for r in vrs:
            s.raw(vr(r))
        return s

    def get_all(self, slot=0):
        for op in (GET_REAL, GET_INTEGER, GET_BOOLEAN, GET_STRING):
            self.raw(op, slot, 250, 0)
        return self

    def set_integer(self, pairs, slot=0):
        s = self.raw(SET_INTEGER, slot, len(pairs), 0)
        for r, _ in pairs:
            s.raw(vr(r))
        for _, x in pairs:
            s.raw(integer(x))
        return s

    def set_boolean(self, pairs, slot=0):
        s = self.raw(SET_BOOLEAN, slot, len(pairs), 0)
        for r, _ in pairs:
            s.raw(vr(r))
        for _, x in pairs:
            s.raw(boolean(x))
        return s

    def set_string(self, pairs, slot=0):
        s = self.raw(SET_STRING, slot, len(pairs), 0)
        for r, _ in pairs:
            s.raw(vr(r))
        for _, text in pairs:
            b = text.encode()
            assert len(b) < 40
            s.raw(len(b), b)
        return s

    def step(self, h=1e-3, slot=0, tc=None):
        s = self.raw(DO_STEP, slot)
        s.raw(0) if tc is None else s.raw(4, real(tc))
        s.raw(0) if h == 1e-3 else s.raw(3, real(h))
        return s.raw(boolean(True))

    def run(self, steps=1000, slot=0, hsel=0, z_ref=5.0, mass=2.0, disturbance=False):
        """A closed-loop run; above 256, steps are taken in multiples of 8 (rounded)."""
        flags = 2 if disturbance else 0
        if steps > 256:
            assert steps <= 2048
            n, flags = round(steps / 8) - 1, flags | 1
        else:
            n = steps - 1
        return self.raw(RUN, slot, n, flags, hsel, int(z_ref * 10), int((mass - 0.5) * 25))

    def get_state(self, k=0, slot=0):
        return self.raw(GET_STATE, slot, k, 0)

    def set_state(self, k=0, slot=0):
        return self.raw(SET_STATE, slot, k)

    def free_state(self, k=0, slot=0):
        return self.raw(FREE_STATE, slot, k, 0)

    def serialize(self, k=0, buf=0, slot=0, round_trip=True, mode=0):
        return self.raw(SERIALIZE, slot, k, buf, mode | (0x80 if round_trip else 0))

    def deserialize(self, k=0, buf=0, slot=0, mode=0, extra=b""):
        return self.raw(DESERIALIZE, slot, k, buf, mode, extra)

    def status(self, which, kind, slot=0):
        return self.raw(STATUS, slot, which, 0, kind, 0)

    def unsupported(self, which, slot=0):
        return self.raw(UNSUPPORTED, slot, which)

    def foreign(self, which, slot=0, extra=b""):
        return self.raw(FOREIGN, slot, which, extra)

    def round_trip(self, slot=0):
        return self.raw(ROUND_TRIP, slot)

    def reenter(self, slot=0):
        return self.raw(REENTER, slot)

    def platform(self):
        return self.raw(PLATFORM)


def vrs_of(model: str) -> dict[str, int]:
    tree = ET.parse(ROOT / "modelDescription" / f"{model}.xml")
    return {v.get("name"): int(v.get("valueReference")) for v in tree.iter("ScalarVariable")}


PROBE = {"u": 0, "y": 1, "n": 2, "steps": 3, "flag": 4, "label": 5, "panic_at_step": 6}


def common(v: dict[str, int], params: list[tuple[int, float]], outputs: list[int]) -> dict[str, Seq]:
    """Seeds every model gets: life cycle, states, reset, error paths."""
    seeds: dict[str, Seq] = {}

    def started(params=params) -> Seq:
        s = Seq().instantiate().setup(stop=10.0).enter()
        if params:
            s.set_real(params)
        return s.get_real(outputs).exit()

    seeds["lifecycle"] = started().run(1000).get_all().terminate().free()
    seeds["steps"] = started()
    for _ in range(20):
        seeds["steps"].step().get_real(outputs)
    seeds["steps"].terminate().reset().setup().enter().exit().step().free()
    seeds["state_round_trip"] = (
        started().run(200).get_state(0).serialize(0, 0).run(100).set_state(0).round_trip()
        .deserialize(1, 0).set_state(1).run(50).serialize(1, 1).free_state(0).free_state(1)
        .terminate().free())
    seeds["state_corrupt"] = (
        started().run(10).get_state(0).serialize(0, 0)
        .deserialize(1, 0, mode=1, extra=bytes([0, 40, 0, 0xFF]))          # flipped, bad CRC
        .deserialize(1, 0, mode=2, extra=bytes([0, 60, 0, 0x10]))          # flipped, CRC fixed
        .deserialize(2, 0, mode=4, extra=struct.pack("<H", 30))            # truncated, fixed
        .deserialize(3, 0, mode=5, extra=bytes([0, 0]) + struct.pack("<H", 16) + bytes(16))
        .deserialize(3, 0, mode=7, extra=bytes([1, 10]))                   # NULL data, size 11
        .set_state(1).set_state(2).free())
    seeds["reset_rerun"] = (
        started().run(300).terminate().reset().setup(start=1.0).enter().exit()
        .step().run(300).get_all().terminate().free())
    seeds["two_instances"] = (
        started().instantiate(slot=1).setup(slot=1).enter(slot=1).exit(slot=1)
        .run(100, slot=0).run(100, slot=1).get_state(0, slot=0).set_state(0, slot=1)
        .round_trip(slot=1).free(slot=0).free(slot=1))
    seeds["errors"] = (
        Seq().instantiate(guid_mode=3).instantiate(name_mode=2).instantiate(name_mode=4)
        .instantiate(res_mode=5).instantiate(flags=0x31).instantiate(flags=0x52)
        .instantiate(flags=0x94).instantiate().step().get_real(outputs).exit()
        .set_real([(outputs[0], 1.0)]).setup().enter().set_real([(len(v) + 5, 1.0)])
        .reset().setup().enter().set_real([(params[0][0], float("nan"))] if params else [])
        .exit().step(h=0.0).step(h=-1.0).step(h=float("inf")).step(tc=7.0).step()
        .terminate().terminate().step().free())
    seeds["status"] = started().step()
    for which in range(5):
        for kind in range(4):
            seeds["status"].status(which, kind)
    for which in range(4):
        seeds["status"].unsupported(which)
    seeds["status"].platform().free()
    seeds["logging"] = (
        started().debug_logging(on=False, idx=(0, 1)).debug_logging(on=True, idx=(5,))
        .debug_logging(on=False).run(20).debug_logging(on=True, idx=(2, 3, 4))
        .debug_logging(on=True, idx=(6,)).debug_logging(on=True, idx=(9,)).free())
    seeds["foreign"] = started()
    for which in range(9):
        seeds["foreign"].foreign(which, extra=b"\x00" if which == 7 else b"")
    seeds["foreign"].free()
    seeds["reenter"] = started().reenter().step(h=-1.0).reset().reenter().setup().enter().exit().free()
    seeds["tunable_after_init"] = started().run(50)
    if params:
        seeds["tunable_after_init"].set_real([(r, x * 2 + 1) for r, x in params]).run(50)
    seeds["tunable_after_init"].free()
    return seeds


def controller_seeds() -> dict[str, Seq]:
    v = vrs_of("AltitudeController")
    params = [(v["a0"], 10.0), (v["beta"], 1.5), (v["delta"], 1.0), (v["m_hat_start"], 2.0)]
    outputs = [v[n] for n in ("thrust", "m_hat", "d_hat", "s", "e")]
    seeds = common(v, params, outputs)
    inputs = [(v["z_ref"], 5.0)]
    seeds["s2_payload"] = (
        Seq().instantiate().setup(stop=20.0).enter().set_real(inputs).exit()
        .run(2048, mass=2.0).run(2048, mass=3.0, disturbance=True).get_all().free())
    seeds["stsmc"] = (
        Seq().instantiate().setup().enter().set_integer([(v["law"], 2)]).set_real(inputs).exit()
        .run(1000).get_all().free())
    seeds["enums"] = (
        Seq().instantiate().setup().enter()
        .set_integer([(v["derivative_form"], 2), (v["adaptation"], 2)]).exit().run(200)
        .reset().setup().enter().set_integer([(v["adaptation"], 3), (v["law"], 7)]).exit()
        .run(100).get_all().free())
    seeds["tilt_saturation"] = (
        Seq().instantiate().setup().enter()
        .set_real([(v["thrust_max"], 25.0), (v["phi"], 1.2), (v["theta"], 1.0), (v["q"], 1.0),
                   (v["p"], 3.0)]).exit().run(500).get_all().free())
    return seeds


def plant_seeds() -> dict[str, Seq]:
    v = vrs_of("QuadrotorPlant")
    params = [(v["m_start"], 2.0), (v["kd_z"], 0.01), (v["internal_step"], 1e-3)]
    outputs = [v[n] for n in ("z", "vz", "az", "mass", "d")]
    seeds = common(v, params, outputs)
    seeds["s2_payload"] = (
        Seq().instantiate().setup(stop=20.0).enter()
        .set_real([(v["load_time_1"], 1.0), (v["load_delta_1"], 1.0), (v["load_time_2"], 1.5),
                   (v["load_delta_2"], -0.5), (v["d_amplitude"], 2.0), (v["d_omega"], 3.0)])
        .exit().run(2048, z_ref=5.0).get_all().free())
    seeds["motor_ground"] = (
        Seq().instantiate().setup().enter()
        .set_real([(v["motor_tau"], 0.05), (v["z_start"], 0.0)]).set_boolean([(v["ground"], True)])
        .exit().set_real([(v["thrust"], 5.0)]).step().step(h=0.01).run(300).get_all().free())
    seeds["attitude"] = (
        Seq().instantiate().setup().enter()
        .set_real([(v["phi_start"], 0.1), (v["theta_start"], -0.1), (v["Izz"], 3.0)]).exit()
        .set_real([(v["tau_x"], 0.01), (v["tau_y"], -0.02), (v["tau_z"], 0.03), (v["d_ext"], 1.0)])
        .step(h=0.0105).step(h=0.02).get_all().free())
    seeds["bad_mass"] = (
        Seq().instantiate().setup().enter()
        .set_real([(v["load_time_1"], 0.01), (v["load_delta_1"], -3.0)]).exit()
        .set_real([(v["load_time_1"], 0.01), (v["load_delta_1"], -1.0)]).exit().run(50)
        .status(3, 3).free())
    return seeds


def probe_seeds() -> dict[str, Seq]:
    v = PROBE
    seeds = common(v, [], [v["y"]])
    seeds["strings"] = (
        Seq().instantiate().set_string([(v["label"], "hello %s %n")]).setup().enter()
        .set_string([(v["label"], "x")]).raw(GET_STRING, 0, 1, 0, vr(v["label"])).exit()
        .set_string([(v["label"], "late")]).get_all().get_state(0).serialize(0, 0).free_state(0).free())
    seeds["panic"] = (
        Seq().instantiate().setup().enter().set_integer([(v["panic_at_step"], 3), (v["n"], 5)])
        .set_boolean([(v["flag"], True)]).exit().step().step().step().step().get_all()
        .reset().free())
    return seeds


# ----- FMI 3.0 (fuzz/src/fmi3.rs): opcodes in the order of `Harness::op` ----------------------
(F3_INSTANTIATE, F3_FREE, F3_ENTER_INIT, F3_EXIT_INIT, F3_TERMINATE, F3_RESET, F3_DEBUG_LOGGING,
 F3_SET_FLOAT64, F3_GET_FLOAT64, F3_INT64, F3_BOOLEAN, F3_DO_STEP, F3_GET_STATE, F3_SET_STATE,
 F3_FREE_STATE, F3_SERIALIZE, F3_NOT_OFFERED, F3_GET_FLOAT32, F3_REENTER) = range(19)


def f3_real(x: float) -> bytes:
    """An FMI 3.0 f64 operand: mode 0 = raw bits (little-endian)."""
    return bytes([0]) + struct.pack("<d", x)


def fmi3_controller_seeds() -> dict[str, bytes]:
    """Slot 0 (instance byte 0), valid instantiation (flags 2: a name, the token, logging off)."""
    v = vrs_of("AltitudeController")
    life = bytes([F3_INSTANTIATE, 0, 2, F3_ENTER_INIT, 0]) + f3_real(0.0) + f3_real(0.0) + bytes([0])
    life += bytes([F3_SET_FLOAT64, 0, 1, v["z_ref"]]) + f3_real(5.0) + bytes([1])
    life += bytes([F3_EXIT_INIT, 0])
    steps = b"".join(bytes([F3_DO_STEP, 0, 1, 1, 1]) for _ in range(20))
    reads = bytes([F3_GET_FLOAT64, 0, 3, v["thrust"], v["m_hat"], v["s"]])
    seeds = {
        "lifecycle": life + steps + reads + bytes([F3_TERMINATE, 0, F3_RESET, 0, F3_FREE, 0]),
        "states": life + steps + bytes([F3_GET_STATE, 0, 0]) + steps
        + bytes([F3_SET_STATE, 0, 0, F3_SERIALIZE, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3, F3_FREE_STATE, 0, 0]),
        "not_offered": life + b"".join(bytes([F3_NOT_OFFERED, 0, k]) for k in range(21)),
        "bad": bytes([F3_INSTANTIATE, 1, 6, F3_INSTANTIATE, 0, 18, F3_DO_STEP, 6, 1, 1, 1, F3_GET_FLOAT32, 7, 1, 0])
        + life + bytes([F3_REENTER, 0, F3_INT64, 0, v["law"], 7, 0, 0, 0, 0, 0, 0, 0, F3_BOOLEAN, 0, 255, 1]),
    }
    return seeds


# The Model Exchange harness (fuzz/src/me.rs): version byte, then opcodes % 20.
ME_UNIT, ME_UPDATE, ME_SET_TIME, ME_SET_STATES, ME_GET, ME_SET_REAL, ME_ROUND_TRIP, ME_DO_STEP = (
    0, 6, 8, 10, 13, 16, 17, 18)
ME_NX, ME_NZ = 13, 2


def me_small(x: int) -> bytes:
    """A small real of the ME harness: x/4 (x an i8)."""
    return bytes([2, x & 0xFF])


def me_plant_seeds() -> dict[str, bytes]:
    """Both versions: a life cycle into Continuous-Time Mode, an integration step by hand, the
    event update, a state round trip (in memory and serialized), a drop onto the ground, and the
    refusals (NULL and short arrays, NaN states, DoStep)."""
    life = bytes([ME_UNIT, 0, ME_UNIT, 1, ME_UPDATE, ME_UNIT, 2])
    states = bytes([ME_SET_STATES, 4]) + b"".join(me_small(x) for x in [0, 0, 4, 0, 0, -8] + [0] * 7)
    step = (bytes([ME_SET_TIME]) + me_small(1) + states
            + bytes([ME_GET, 1, 4, ME_GET, 2, 4, ME_GET, 0, 4, ME_GET, 3, 4, ME_UNIT, 6]))
    event = bytes([ME_UNIT, 3, ME_UPDATE, ME_UNIT, 2])
    trip = bytes([ME_ROUND_TRIP]) + b"".join(me_small(1) for _ in range(ME_NX)) + bytes([0])
    trip_bytes = bytes([ME_ROUND_TRIP]) + b"".join(me_small(2) for _ in range(ME_NX)) + bytes([1])
    bad = (bytes([ME_GET, 1, 0x84, ME_GET, 2, 0, ME_SET_STATES, 4, 1, 2]) + bytes(24)
           + bytes([ME_DO_STEP]))
    seeds = {}
    for v, tag in ((0, "fmi2"), (1, "fmi3")):
        seeds[f"{tag}-life"] = bytes([v]) + life + step + event + step
        seeds[f"{tag}-states"] = bytes([v]) + life + step + trip + trip_bytes
        seeds[f"{tag}-bad"] = bytes([v]) + life + bad
        seeds[f"{tag}-params"] = (bytes([v, ME_SET_REAL, 20, 2, 8, ME_SET_REAL, 30, 2, 40]) + life
                                  + bytes([ME_SET_REAL, 0, 2, 80]) + event)
    return seeds


def main() -> int:
    out = ROOT / "fuzz" / "corpus"
    d = out / "me_plant"
    d.mkdir(parents=True, exist_ok=True)
    for old in d.glob("seed-*"):
        old.unlink()
    for name, b in me_plant_seeds().items():
        (d / f"seed-{name}").write_bytes(b)
    print(f"{d.relative_to(ROOT)}: {len(me_plant_seeds())} seeds")
    d = out / "fmi3_controller"
    d.mkdir(parents=True, exist_ok=True)
    for old in d.glob("seed-*"):
        old.unlink()
    for name, b in fmi3_controller_seeds().items():
        (d / f"seed-{name}").write_bytes(b)
    print(f"{d.relative_to(ROOT)}: {len(fmi3_controller_seeds())} seeds")
    for target, make in (("fmi2_controller", controller_seeds), ("fmi2_plant", plant_seeds),
                         ("fmi2_probe", probe_seeds)):
        d = out / target
        d.mkdir(parents=True, exist_ok=True)
        for old in d.glob("seed-*"):
            old.unlink()
        seeds = make()
        for name, seq in seeds.items():
            (d / f"seed-{name}").write_bytes(bytes(seq.b))
        print(f"{d.relative_to(ROOT)}: {len(seeds)} seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
