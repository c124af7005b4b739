"""Campaign files: the TOML schema, its validation, and the built-in campaigns.

A campaign file (``builtin/envelope.toml`` is the commented example)::

    name = "mine"                # required; letters, digits, - and _
    description = "..."          # optional
    seed = 1                     # required, integer >= 0
    points = 64                  # Sobol points, each flown by every law (integer >= 0)
    laws = ["lrsmc", "stsmc"]    # optional (default both)
    observers = ["kalman", "off"]  # optional (default ["kalman"], SPEC v3's default): the controller's observer
    [factors]                    # every factor of SPEC 7; [lo, hi], a number (fixed) or {values = [...]}
    [base]                       # the slices' base point: every factor (payload / d_amplitude may be absolute)
    [[slices]]                   # optional: name, x, y (two different factors), n (points per continuous axis)
    [controller] / [plant]       # optional: further fixed FMU parameters (not those the mission sets)

:func:`load` refuses a bad file before anything runs (:class:`CampaignError`, naming the file, the key
and what is allowed): an unknown key, a value of the wrong type, a range with lo > hi, a step that is
not positive or does not divide the mission's event times, a continuous step range.
:func:`check_against_fmus` then checks every FMU parameter the campaign can produce (at every corner of
the factor box and at the base point) against the range the FMU's model description declares.
"""

from __future__ import annotations

import itertools
import math
import re
import tomllib
from pathlib import Path
from typing import Any, Mapping

from .design import FACTOR_NAMES, FACTOR_UNITS, LAW_NAMES, OBSERVER_NAMES, Campaign, Factor, Slice
from .mission import DURATION, MISSION_CONTROLLER_NAMES, MISSION_PLANT_NAMES, PICKUP, RELEASE, mission_parameters

__all__ = ["BUILTIN", "CampaignError", "load", "parse", "check_against_fmus", "builtin_names"]

BUILTIN_DIR = Path(__file__).resolve().parent / "builtin"
"""Where the built-in campaigns live (one TOML file each)."""

TOP_KEYS = ("name", "description", "seed", "points", "laws", "observers", "factors", "base", "slices", "controller", "plant")
SLICE_KEYS = ("name", "x", "y", "n")
BASE_ALIASES = {"payload": "payload_ratio", "d_amplitude": "d_amplitude_ratio"}
"""Absolute base values accepted instead of the ratio factors (kg, N)."""

# Plain bounds of the factors (independent of the FMUs): (lo, hi, open at lo, what is allowed).
_BOUNDS: Mapping[str, tuple[float, float, bool, str]] = {
    "m0": (0.0, math.inf, True, "m0 > 0 kg"),
    "payload_ratio": (0.0, math.inf, False, "payload_ratio >= 0"),
    "belief_error": (-1.0, math.inf, True, "belief_error > -1 (the controller must be told a positive mass)"),
    "margin": (0.0, math.inf, True, "margin > 0"),
    "motor_tau": (0.0, math.inf, False, "motor_tau >= 0 s"),
    "d_amplitude_ratio": (0.0, math.inf, False, "d_amplitude_ratio >= 0"),
    "d_omega": (-math.inf, math.inf, False, "any finite d_omega"),
    "noise": (0.0, math.inf, False, "noise >= 0"),
    "step": (0.0, math.inf, True, "step > 0 s, dividing 15 s (the pick-up and release times)"),
}


class CampaignError(ValueError):
    """A campaign file (or built-in name) that cannot be flown; the message says why."""


def builtin_names() -> list[str]:
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.toml"))


def load(name_or_file: str | Path) -> Campaign:
    """A built-in campaign by name, or a campaign TOML file."""
    text = str(name_or_file)
    builtin = BUILTIN_DIR / f"{text}.toml"
    if "/" not in text and not text.endswith(".toml") and builtin.is_file():
        return parse(builtin.read_text(encoding="utf-8"), f"built-in campaign {text!r}", source="built-in")
    path = Path(name_or_file)
    if not path.is_file():
        raise CampaignError(f"{text}: no such campaign file, and not a built-in campaign ({', '.join(builtin_names())})")
    return parse(path.read_text(encoding="utf-8"), str(path), source=str(path))


def parse(text: str, where: str, source: str = "") -> Campaign:
    """Parse and validate a campaign's TOML text (``where`` names it in errors)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(f"{where}: not valid TOML: {exc}") from None
    return _Parser(where).campaign(data, source)


class _Parser:
    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, key: str, problem: str, allowed: str) -> CampaignError:
        return CampaignError(f"{self.where}: {key}: {problem}; allowed: {allowed}")

    def keys(self, table: Mapping[str, Any], allowed: tuple[str, ...], prefix: str) -> None:
        for key in table:
            if key not in allowed:
                raise self.fail(f"{prefix}{key}", "unknown key", ", ".join(allowed))

    def number(self, value: Any, key: str, allowed: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(key, f"{value!r} is not a finite number", allowed)
        return float(value)

    def integer(self, data: Mapping[str, Any], key: str, lo: int, name: str | None = None) -> int:
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            problem = f"{value!r} is not an integer >= {lo}" if key in data else "missing"
            raise self.fail(name or key, problem, f"an integer >= {lo}")
        return value

    def bounded(self, name: str, value: float, key: str) -> float:
        lo, hi, open_lo, allowed = _BOUNDS[name]
        if value < lo or value > hi or (open_lo and value == lo):
            raise self.fail(key, f"{value!r} is out of range", allowed)
        if name == "step":
            for t in (PICKUP, RELEASE, DURATION):
                n = round(t / value)
                if n < 1 or abs(n * value - t) > 1e-9 * t:
                    raise self.fail(key, f"{value!r} s does not divide {t:g} s", allowed)
        return value

    def factor(self, name: str, value: Any) -> Factor:
        key = f"factors.{name}"
        allowed = f"[lo, hi] with lo <= hi, a number, or {{values = [...]}} ({_BOUNDS[name][3]}; unit {FACTOR_UNITS[name]})"
        if isinstance(value, dict):
            self.keys(value, ("values",), key + ".")
            values = value.get("values")
            if not isinstance(values, list) or not values:
                raise self.fail(key, "values must be a non-empty list of numbers", allowed)
            return Factor(name, values=tuple(self.bounded(name, self.number(v, key, allowed), key) for v in values))
        if isinstance(value, list):
            if len(value) != 2:
                raise self.fail(key, f"a range has two numbers, not {len(value)}", allowed)
            lo, hi = (self.bounded(name, self.number(v, key, allowed), key) for v in value)
            if lo > hi:
                raise self.fail(key, f"lo {lo!r} > hi {hi!r}", allowed)
            if name == "step" and lo != hi:
                raise self.fail(key, "the step is discrete", "{values = [...]} or one number")
            return Factor(name, lo, hi)
        v = self.bounded(name, self.number(value, key, allowed), key)
        return Factor(name, v, v)

    def base(self, table: Any, factors: Mapping[str, Factor]) -> dict[str, float]:
        if not isinstance(table, dict):
            raise self.fail("base", "missing or not a table", "a table with every factor")
        self.keys(table, FACTOR_NAMES + tuple(BASE_ALIASES), "base.")
        out: dict[str, float] = {}
        for alias, name in BASE_ALIASES.items():
            if alias in table and name in table:
                raise self.fail(f"base.{alias}", f"given together with base.{name}", "one of the two")
        m0 = self.bounded("m0", self.number(table.get("m0"), "base.m0", _BOUNDS["m0"][3]), "base.m0")
        for name in FACTOR_NAMES:
            alias = next((a for a, n in BASE_ALIASES.items() if n == name and a in table), None)
            key = f"base.{alias or name}"
            if alias is None and name not in table:
                raise self.fail(key, "missing", "every factor of " + ", ".join(FACTOR_NAMES))
            value = self.number(table[alias or name], key, _BOUNDS[name][3])
            if alias == "payload":
                value /= m0
            elif alias == "d_amplitude":
                value /= m0 * 9.8
            out[name] = self.bounded(name, value, key)
        return out

    def slices(self, items: Any, factors: Mapping[str, Factor]) -> tuple[Slice, ...]:
        if not isinstance(items, list):
            raise self.fail("slices", "not an array of tables", "[[slices]] tables with name, x, y, n")
        out = []
        for i, item in enumerate(items):
            key = f"slices[{i}]"
            if not isinstance(item, dict):
                raise self.fail(key, "not a table", "name, x, y, n")
            self.keys(item, SLICE_KEYS, key + ".")
            name = item.get("name")
            if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_-]+", name) or name == "sobol":
                raise self.fail(f"{key}.name", f"{name!r}", "a name of letters, digits, - and _ (not 'sobol')")
            for axis in ("x", "y"):
                if item.get(axis) not in FACTOR_NAMES:
                    raise self.fail(f"{key}.{axis}", f"{item.get(axis)!r} is not a factor", ", ".join(FACTOR_NAMES))
            if item["x"] == item["y"]:
                raise self.fail(f"{key}.y", "the same factor as x", "two different factors")
            out.append(Slice(name, item["x"], item["y"], self.integer(item, "n", 2, f"{key}.n")))
        if len({s.name for s in out}) != len(out):
            raise self.fail("slices", "two slices have the same name", "distinct names")
        return tuple(out)

    def fixed(self, table: Any, key: str, reserved: frozenset[str]) -> dict[str, Any]:
        if not isinstance(table, dict):
            raise self.fail(key, "not a table", "a table of FMU parameter names and values")
        for name, value in table.items():
            if name in reserved or name in ("law", "observer"):
                raise self.fail(f"{key}.{name}", "set by the mission or the design", "any other parameter of the FMU")
            if not isinstance(value, (int, float, bool, str)):
                raise self.fail(f"{key}.{name}", f"{value!r}", "a number, a Boolean or an enumeration item name")
        return dict(table)

    def campaign(self, data: Mapping[str, Any], source: str) -> Campaign:
        self.keys(data, TOP_KEYS, "")
        name = data.get("name")
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_-]+", name):
            raise self.fail("name", f"{name!r}" if "name" in data else "missing", "letters, digits, - and _")
        if "description" in data and not isinstance(data["description"], str):
            raise self.fail("description", "not a string", "a string")
        seed = self.integer(data, "seed", 0)
        points = self.integer(data, "points", 0)
        laws = data.get("laws", list(LAW_NAMES))
        if not isinstance(laws, list) or not laws or any(law not in LAW_NAMES for law in laws) or len(set(laws)) != len(laws):
            raise self.fail("laws", f"{laws!r}", "a non-empty list of distinct laws from " + ", ".join(LAW_NAMES))
        observers = data.get("observers", ["kalman"])
        if (not isinstance(observers, list) or not observers or any(o not in OBSERVER_NAMES for o in observers)
                or len(set(observers)) != len(observers)):
            raise self.fail("observers", f"{observers!r}",
                            "a non-empty list of distinct observer settings from " + ", ".join(OBSERVER_NAMES))
        table = data.get("factors")
        if not isinstance(table, dict):
            raise self.fail("factors", "missing or not a table", "a table with every factor")
        self.keys(table, FACTOR_NAMES, "factors.")
        for f in FACTOR_NAMES:
            if f not in table:
                raise self.fail(f"factors.{f}", "missing", "every factor of " + ", ".join(FACTOR_NAMES))
        factors = {f: self.factor(f, table[f]) for f in FACTOR_NAMES}
        base = self.base(data.get("base"), factors)
        slices = self.slices(data.get("slices", []), factors)
        if points == 0 and not slices:
            raise self.fail("points", "0 points and no slices: nothing to fly", "points >= 1 or a slice")
        controller = self.fixed(data.get("controller", {}), "controller", MISSION_CONTROLLER_NAMES)
        plant = self.fixed(data.get("plant", {}), "plant", MISSION_PLANT_NAMES)
        return Campaign(name=name, seed=seed, points=points, laws=tuple(laws), factors=factors, base=base,
                        slices=slices, observers=tuple(observers), controller=controller, plant=plant, source=source)


def _bounds(variable: Any) -> tuple[float, float]:
    lo = float(variable.min) if getattr(variable, "min", None) is not None else -math.inf
    hi = float(variable.max) if getattr(variable, "max", None) is not None else math.inf
    return lo, hi


def check_against_fmus(campaign: Campaign, controller_md: Any, plant_md: Any) -> None:
    """Refuse a campaign that would set an FMU parameter outside its declared range, or a parameter
    the FMU does not have (``*_md``: fmpy model descriptions)."""
    where = campaign.source or campaign.name
    tables = {"controller": {v.name: v for v in controller_md.modelVariables},
              "plant": {v.name: v for v in plant_md.modelVariables}}
    observer = tables["controller"].get("observer")
    if observer is None or observer.causality != "parameter":
        raise CampaignError(f"{where}: observers: the controller FMU has no parameter observer; allowed: SPEC v3's "
                            "AltitudeController (every run sets its observer)")
    for who, extra in (("controller", campaign.controller), ("plant", campaign.plant)):
        for name in extra:
            var = tables[who].get(name)
            if var is None or var.causality != "parameter":
                raise CampaignError(f"{where}: {who}.{name}: not a parameter of the {who} FMU; allowed: its parameters "
                                    f"({', '.join(sorted(n for n, v in tables[who].items() if v.causality == 'parameter'))})")
            value = extra[name]
            if var.type == "Real" and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise CampaignError(f"{where}: {who}.{name}: {value!r} is not a number; allowed: a Real in {list(_bounds(var))}")
            if var.type == "Real" and not _bounds(var)[0] <= float(value) <= _bounds(var)[1]:
                lo, hi = _bounds(var)
                raise CampaignError(f"{where}: {who}.{name}: {value!r} is out of range; allowed: [{lo:g}, {hi:g}] "
                                    "(the FMU's declared range)")
    corners = [dict(zip(FACTOR_NAMES, c)) for c in itertools.product(
        *[(f.values if f.discrete else (f.lo, f.hi)) for f in (campaign.factors[n] for n in FACTOR_NAMES)])]
    for point, key in [(c, "factors") for c in corners] + [(dict(campaign.base), "base")]:
        ctrl, plant = mission_parameters(point)
        for who, params in (("controller", ctrl), ("plant", plant)):
            for name, value in params.items():
                var = tables[who].get(name)
                if var is None or isinstance(value, bool):
                    continue
                lo, hi = _bounds(var)
                if not lo <= float(value) <= hi:
                    raise CampaignError(
                        f"{where}: {key}: gives the {who} FMU's {name} = {value!r} at "
                        + ", ".join(f"{k}={point[k]:g}" for k in FACTOR_NAMES)
                        + f"; allowed: the FMU accepts {name} in [{lo:g}, {hi:g}]")


BUILTIN = ("envelope", "quick")
"""The campaigns that ship built in (``builtin/*.toml``)."""
