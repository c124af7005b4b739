"""A campaign as data (SPEC section 7): factors, the Sobol design, the slices, and its runs.

A :class:`Campaign` is a seed, a number of Sobol points, the laws and the observer settings every
point is flown with (SPEC 7: ``law`` and, v3, ``observer`` are factors every point is flown by all
of), the range of each factor, the base point and the slices (grids over two factors with the others
at the base point).  :meth:`Campaign.runs` lists every run in a fixed order: the Sobol points first
(point ``p`` flown by each law in turn and, per law, by each observer setting: run
``(p * len(laws) + j) * len(observers) + o``), then each slice's grid points.
The Sobol sequence is scipy's scrambled ``qmc.Sobol`` over all nine factors in
:data:`FACTOR_NAMES` order, seeded with the campaign seed, so the first ``n`` points of any campaign
with the same seed and factor ranges are the same: ``quick`` is a prefix of ``envelope``.

Each run's noise seed derives from the campaign seed and the run's point (numpy ``SeedSequence``
with the point index as spawn key): every law and observer setting of a point flies the same noise
realisation, as the scenarios do, and no two points share one.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping

import numpy as np

__all__ = [
    "FACTOR_NAMES",
    "FACTOR_UNITS",
    "LAW_NAMES",
    "OBSERVER_NAMES",
    "Factor",
    "Slice",
    "RunSpec",
    "Campaign",
    "point_seed",
]

FACTOR_NAMES: tuple[str, ...] = (
    "m0", "payload_ratio", "belief_error", "margin", "motor_tau", "d_amplitude_ratio", "d_omega", "noise", "step",
)
"""The nine factors of SPEC 7, in the order of the Sobol dimensions."""

FACTOR_UNITS: Mapping[str, str] = {
    "m0": "kg", "payload_ratio": "x m0", "belief_error": "1", "margin": "x (m0+payload) g", "motor_tau": "s",
    "d_amplitude_ratio": "x m0 g", "d_omega": "rad/s", "noise": "x E1's RTK noise", "step": "s",
}
"""What each factor's number means."""

LAW_NAMES: tuple[str, ...] = ("lrsmc", "stsmc")
OBSERVER_NAMES: tuple[str, ...] = ("kalman", "off")
"""The controller's ``observer`` settings (SPEC 2.i): v3's Kalman filter (the default) and v2's raw inputs."""


@dataclass(frozen=True)
class Factor:
    """A factor's range: ``[lo, hi]`` (continuous; ``lo == hi`` fixes it) or ``values`` (discrete)."""

    name: str
    lo: float = 0.0
    hi: float = 0.0
    values: tuple[float, ...] = ()

    @property
    def discrete(self) -> bool:
        return bool(self.values)

    def at(self, u: float) -> float:
        """The factor's value at the unit coordinate ``u`` in [0, 1)."""
        if self.values:
            return float(self.values[min(int(u * len(self.values)), len(self.values) - 1)])
        return float(self.lo + u * (self.hi - self.lo))

    def grid(self, n: int) -> list[float]:
        """``n`` evenly spaced values over the range (every value of a discrete factor)."""
        if self.values:
            return [float(v) for v in self.values]
        return [float(v) for v in np.linspace(self.lo, self.hi, n)]


@dataclass(frozen=True)
class Slice:
    """A grid over factors ``x`` and ``y`` (``n`` points over each continuous one), the rest at the base."""

    name: str
    x: str
    y: str
    n: int


@dataclass(frozen=True)
class RunSpec:
    """One run: a point of the design flown with one law."""

    index: int
    point: int
    group: str
    """``"sobol"`` or the slice's name."""
    law: str
    values: Mapping[str, float]
    """The nine factors (:data:`FACTOR_NAMES`)."""
    seed: int
    """Seed of the measurement noise."""
    observer: str = "kalman"
    """The controller's ``observer`` setting (:data:`OBSERVER_NAMES`)."""


def point_seed(campaign_seed: int, point: int) -> int:
    """The noise seed of a point: numpy ``SeedSequence(campaign_seed, spawn_key=(point,))``, 63 bits."""
    state = np.random.SeedSequence(campaign_seed, spawn_key=(point,)).generate_state(2, dtype=np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1]))


@dataclass(frozen=True)
class Campaign:
    """A campaign; see the module docstring.  Build one with :mod:`hoverload.campaign.schema`."""

    name: str
    seed: int
    points: int
    laws: tuple[str, ...]
    factors: Mapping[str, Factor]
    base: Mapping[str, float]
    slices: tuple[Slice, ...] = ()
    observers: tuple[str, ...] = ("kalman",)
    """The ``observer`` settings every point is flown with (:data:`OBSERVER_NAMES`)."""
    controller: Mapping[str, float | int | bool | str] = field(default_factory=dict)
    """Extra fixed controller parameters (FMI names), the same for every run."""
    plant: Mapping[str, float | int | bool | str] = field(default_factory=dict)
    """Extra fixed plant parameters (FMI names), the same for every run."""
    source: str = ""
    """Where it came from: ``built-in`` or the TOML file's path (not part of its identity)."""

    # ------------------------------------------------------------------ the design
    def sobol_unit(self, n: int | None = None) -> np.ndarray:
        """The first ``n`` (default :attr:`points`) scrambled Sobol points in [0, 1)^9."""
        from scipy.stats import qmc

        n = self.points if n is None else n
        engine = qmc.Sobol(d=len(FACTOR_NAMES), scramble=True, rng=np.random.default_rng(self.seed))
        with warnings.catch_warnings():  # balance warning for n not a power of 2: a prefix is what we want
            warnings.simplefilter("ignore", UserWarning)
            return engine.random(n)

    def point_values(self) -> list[tuple[str, dict[str, float]]]:
        """Every point of the design: ``(group, factor values)``, Sobol points then slice grids."""
        out: list[tuple[str, dict[str, float]]] = []
        for u in self.sobol_unit():
            out.append(("sobol", {f: self.factors[f].at(float(x)) for f, x in zip(FACTOR_NAMES, u)}))
        for sl in self.slices:
            for y in self.factors[sl.y].grid(sl.n):
                for x in self.factors[sl.x].grid(sl.n):
                    values = dict(self.base)
                    values[sl.x], values[sl.y] = x, y
                    out.append((sl.name, values))
        return out

    def runs(self) -> list[RunSpec]:
        """Every run, in index order (see the module docstring)."""
        out = []
        per_point = len(self.laws) * len(self.observers)
        for p, (group, values) in enumerate(self.point_values()):
            seed = point_seed(self.seed, p)
            for j, law in enumerate(self.laws):
                for o, observer in enumerate(self.observers):
                    index = p * per_point + j * len(self.observers) + o
                    out.append(RunSpec(index, p, group, law, values, seed, observer))
        return out

    def __len__(self) -> int:
        per_slice = sum(len(self.factors[s.x].grid(s.n)) * len(self.factors[s.y].grid(s.n)) for s in self.slices)
        return (self.points + per_slice) * len(self.laws) * len(self.observers)

    # ------------------------------------------------------------------ identity
    def definition(self) -> dict[str, Any]:
        """The campaign as JSON-ready data (everything its rows depend on; not ``source``)."""
        d = asdict(self)
        d.pop("source")
        d["factors"] = {k: ({"values": list(f.values)} if f.discrete else {"range": [f.lo, f.hi]}) for k, f in self.factors.items()}
        d["slices"] = [asdict(s) for s in self.slices]
        d["laws"] = list(self.laws)
        d["observers"] = list(self.observers)
        return d

    @classmethod
    def from_definition(cls, d: Mapping[str, Any], source: str = "") -> Campaign:
        """The campaign :meth:`definition` describes (a dataset's manifest holds it)."""
        factors = {}
        for name, f in d["factors"].items():
            factors[name] = Factor(name, values=tuple(f["values"])) if "values" in f else Factor(name, *f["range"])
        return cls(name=d["name"], seed=int(d["seed"]), points=int(d["points"]), laws=tuple(d["laws"]), factors=factors,
                   base=dict(d["base"]), slices=tuple(Slice(**s) for s in d["slices"]),
                   observers=tuple(d.get("observers", ("kalman",))), controller=dict(d["controller"]),
                   plant=dict(d["plant"]), source=source)

    def digest(self) -> str:
        """SHA-256 of :meth:`definition` (canonical JSON)."""
        return hashlib.sha256(json.dumps(self.definition(), sort_keys=True).encode()).hexdigest()
