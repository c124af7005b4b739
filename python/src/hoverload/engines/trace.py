"""The native engine's calls recorded: what ``hoverload-engine replay`` makes again on another platform.

:class:`Recorder` stands in for the extension module ``hoverload_engine`` (``with recording(rec):``
makes :mod:`hoverload.engines.native` use it): its ``Fmu`` and ``Flight`` pass every call on to the
real ones and write it, one line each, to the trace (strings as the hex of their UTF-8 bytes, floats
as the 16 hex digits of their bits, lists as their length then items), what the call returned to the
results, and every row a ``fly`` wrote to the records (float64 little-endian); ``fly_watched`` is
recorded as the ``fly`` of each of its chunks.  The format is the one
``engine/src/bin/hoverload-engine.rs`` reads and writes: a replay on another platform (the win64
binaries under wine) is equal to this run when its results and records are equal to these, byte for
byte (issue 17 point 2; tests/python/test_windows_rows.py).
"""

from __future__ import annotations

import contextlib
from typing import Any, Iterator, Sequence

import numpy as np

__all__ = ["Recorder", "recording"]

_WHO = {"controller": "Controller", "plant": "Plant"}
_CALL = {"set_real": "SetReal", "do_step": "DoStep", "get_real": "GetReal", "get_boolean": "GetBoolean"}


def _hex(s: str) -> str:
    return s.encode().hex()


def _bits(values: Sequence[float] | np.ndarray) -> str:
    a = np.ascontiguousarray(values, dtype="<f8").view("<u8")
    return " ".join([str(a.size), *(f"{int(v):016x}" for v in a)])


def _ints(values: Sequence[int]) -> str:
    return " ".join([str(len(values)), *(str(int(v)) for v in values)])


class Recorder:
    """The recording stand-in of ``hoverload_engine`` (see the module docstring)."""

    def __init__(self, native: Any) -> None:
        self.native = native
        self.ABI_VERSION = native.ABI_VERSION
        self.trace: list[str] = []
        self.results: list[str] = []
        self.records: list[bytes] = []
        self.flights: list[dict[str, np.ndarray]] = []
        """Each Flight's schedule as it was handed over (ts, hs, z_ref, nz, nv)."""
        self._fmus = 0
        recorder = self

        class Fmu:
            def __init__(self, path: str, version: int) -> None:
                self.id = recorder._fmus
                recorder._log(f"load {int(version)} {_hex(str(path))}")
                self.inner = native.Fmu(path, version)  # an OSError is not recorded: the run stops there
                recorder._fmus += 1
                recorder.results.append("load")

            def __getattr__(self, name: str) -> Any:
                return getattr(self.inner, name)

            def _call(self, op: str, args: str, result: Any, shown: str) -> Any:
                recorder._log(f"{op} {self.id}" + (f" {args}" if args else ""))
                recorder.results.append(f"{op} {shown}")
                return result

            def instantiate(self, name: str, token: str, resources: str, visible: bool, logging_on: bool) -> Any:
                why = self.inner.instantiate(name, token, resources, visible, logging_on)
                return self._call("instantiate", f"{_hex(name)} {_hex(token)} {_hex(resources)} {int(visible)} {int(logging_on)}",
                                  why, "none" if why is None else _hex(why))

            def set_debug_logging(self, on: bool, categories: list[str]) -> int:
                status = self.inner.set_debug_logging(on, categories)
                return self._call("set_debug_logging", f"{int(on)} {len(categories)} " + " ".join(map(_hex, categories)),
                                  status, str(status))

            def enter_initialization(self, start: float, stop: float | None = None) -> Any:
                failed = self.inner.enter_initialization(start, stop)
                stop_s = "none" if stop is None else _bits([stop]).split()[1]
                return self._call("enter_initialization", f"{_bits([start]).split()[1]} {stop_s}", failed,
                                  "none" if failed is None else f"{failed[0]} {failed[1]}")

            def exit_initialization(self) -> int:
                return self._status("exit_initialization")

            def reset(self) -> int:
                return self._status("reset")

            def terminate(self) -> int:
                return self._status("terminate")

            def _status(self, op: str) -> int:
                status = getattr(self.inner, op)()
                return self._call(op, "", status, str(status))

            def free_instance(self) -> None:
                self.inner.free_instance()
                self._call("free_instance", "", None, "none")

            def clear_log(self) -> None:
                self.inner.clear_log()
                self._call("clear_log", "", None, "none")

            def log(self) -> list[tuple[int, str, str]]:
                lines = self.inner.log()
                shown = " ".join([str(len(lines)), *(f"{s} {_hex(c)} {_hex(m)}" for s, c, m in lines)])
                return self._call("log", "", lines, shown)

            def set_real(self, vrs: list[int], values: list[float]) -> int:
                status = self.inner.set_real(vrs, values)
                return self._call("set_real", f"{_ints(vrs)} {_bits(values)}", status, str(status))

            def get_real(self, vrs: list[int]) -> tuple[int, list[float]]:
                return self._get("get_real", vrs)

            def get_boolean(self, vrs: list[int]) -> tuple[int, list[float]]:
                return self._get("get_boolean", vrs)

            def _get(self, op: str, vrs: list[int]) -> tuple[int, list[float]]:
                status, values = getattr(self.inner, op)(vrs)
                return self._call(op, _ints(vrs), (status, values), f"{status} {_bits(values)}")

            def set_integer(self, vr: int, value: int) -> int:
                return self._set("set_integer", vr, str(int(value)), self.inner.set_integer(vr, value))

            def set_int64(self, vr: int, value: int) -> int:
                return self._set("set_int64", vr, str(int(value)), self.inner.set_int64(vr, value))

            def set_boolean(self, vr: int, value: bool) -> int:
                return self._set("set_boolean", vr, str(int(value)), self.inner.set_boolean(vr, value))

            def set_string(self, vr: int, value: str) -> int:
                return self._set("set_string", vr, _hex(value), self.inner.set_string(vr, value))

            def _set(self, op: str, vr: int, shown_value: str, status: int) -> int:
                return self._call(op, f"{int(vr)} {shown_value}", status, str(status))

        class Flight:
            def __init__(self, width: int, ports: Any, columns: Any, ts: Any, hs: Any, z_ref: Any, nz: Any, nv: Any) -> None:
                self.id = len(recorder.flights)
                self.inner = native.Flight(width, ports, columns, ts, hs, z_ref, nz, nv)
                shown_ports = " ".join(f"{_ints(vrs)} {_ints(cols)}" for vrs, cols in ports)
                arrays = {"ts": ts, "hs": hs, "z_ref": z_ref, "nz": nz, "nv": nv}
                recorder._log(f"flight {int(width)} {shown_ports} {' '.join(str(int(c)) for c in columns)} "
                              + " ".join(_bits(a) for a in arrays.values()))
                recorder.results.append("flight")
                recorder.flights.append({k: np.array(v, dtype=np.float64) for k, v in arrays.items()})

            def __getattr__(self, name: str) -> Any:
                return getattr(self.inner, name)

            def set_row(self, values: list[float]) -> None:
                self.inner.set_row(values)
                recorder._log(f"set_row {self.id} {_bits(values)}")
                recorder.results.append("set_row")

            def fly(self, controller: Any, plant: Any, out: np.ndarray, k0: int, k1: int) -> Any:
                failed = self.inner.fly(controller.inner, plant.inner, out, k0, k1)
                recorder._log(f"fly {self.id} {controller.id} {plant.id} {int(k0)} {int(k1)}")
                recorder.records.append(np.ascontiguousarray(out, dtype="<f8").tobytes())
                shown = "none" if failed is None else f"{failed[0]} {_WHO[failed[1]]} {_CALL[failed[2]]} {failed[3]}"
                recorder.results.append(f"fly {shown}")
                return failed

            def fly_watched(self, controller: Any, plant: Any, out: np.ndarray, k0: int, k1: int, every: int,
                            watched: tuple[list[int], int, float]) -> tuple[int, bool, Any]:
                """``Flight.fly_watched`` as the ``fly`` calls of its chunks (recorded, so the replay
                makes the same calls) and the check of each chunk's rows here, in numpy."""
                cols, z, z_max = watched
                every = max(1, int(every))
                a = k0
                while a < k1:
                    b = min(k1, (a // every + 1) * every)
                    rows = out[a - k0 : b - k0]
                    failed = self.fly(controller, plant, rows, a, b)
                    if failed is not None:
                        return int(failed[0]), False, failed
                    with np.errstate(invalid="ignore"):
                        if (~(np.abs(rows[:, z]) <= z_max)).any() or (~np.isfinite(rows[:, cols])).any():
                            return b, True, None
                    a = b
                return k1, False, None

            def floor(self, *args: Any) -> Any:
                raise NotImplementedError("the benchmark's floor is not recorded")

        self.Fmu, self.Flight = Fmu, Flight

    def _log(self, line: str) -> None:
        self.trace.append(line)

    def write(self, trace: Any) -> None:
        """The trace file ``hoverload-engine replay`` reads."""
        with open(trace, "w", encoding="ascii") as f:
            f.write("\n".join(self.trace) + "\n")

    @property
    def results_text(self) -> str:
        return "\n".join(self.results) + "\n"

    @property
    def records_bytes(self) -> bytes:
        return b"".join(self.records)


@contextlib.contextmanager
def recording(recorder: Recorder) -> Iterator[Recorder]:
    """Within the block, :mod:`hoverload.engines.native` drives ``recorder`` in place of the extension."""
    from . import native

    saved = native.extension
    native.extension = lambda: recorder  # type: ignore[assignment]
    try:
        yield recorder
    finally:
        native.extension = saved
