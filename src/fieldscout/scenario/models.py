"""The scenario file's schema (pydantic v2): one model per TOML table, unknown keys refused.

docs/scenarios.md describes the format; `fieldscout.scenario.load` reads a file with it.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, field_validator, model_validator

from ..errors import did_you_mean

__all__ = [
    "ScenarioSpec",
    "FieldSpec",
    "MotionSpec",
    "PuffSpec",
    "VehicleSpec",
    "SensorSpec",
    "EstimatorSpec",
    "MissionSpec",
    "RunSpec",
    "Ring",
    "Grid",
    "RandomStarts",
    "STARTS_KINDS",
    "TABLES",
]

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
PositiveInt = Annotated[int, Field(ge=1)]
Pair = tuple[float, float]
BoxT = tuple[float, float, float, float]
Pose = tuple[float, float, float]
HeadingWord = Literal["tangent", "outward", "inward", "random"]
RECORD_WORDS = ("final", "events", "all")
#: The most robots one scenario runs. A batch holds ~200 bytes of results a robot in memory, and
#: the start set is built before the run: 1e12 robots would ask for terabytes at once.
MAX_ROBOTS = 10_000_000


def _robot_count(n: int) -> int:
    if n > MAX_ROBOTS:
        raise ValueError(f"{n} robots is more than the {MAX_ROBOTS} one scenario runs: split it into several runs")
    return n


RobotCount = Annotated[int, Field(ge=1), AfterValidator(_robot_count)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _check_box(box: BoxT | None, what: str) -> None:
    if box is not None and not (box[0] < box[1] and box[2] < box[3]):
        raise ValueError(f"{what} is [xmin, xmax, ymin, ymax] with xmin < xmax and ymin < ymax, got {list(box)}")


#: the keys each kind of motion takes (beside ``kind``)
MOTION_KEYS = {"advected": ("velocity",), "rotating": ("rate", "center"), "pulsing": ("amplitude", "period", "phase")}


class MotionSpec(_Strict):
    """``[field.motion]``: the field moves, as `fieldscout.fields.Advected` (``velocity``),
    `Rotating` (``rate``, ``center``) or `Pulsing` (``amplitude``, ``period``, ``phase``)."""

    kind: Literal["advected", "rotating", "pulsing"]
    velocity: Pair | None = None
    rate: float | None = None
    center: Pair | None = None
    amplitude: float | None = None
    period: Positive | None = None
    phase: float | None = None

    @model_validator(mode="after")
    def _keys(self):
        takes = MOTION_KEYS[self.kind]
        wrong = [k for ks in MOTION_KEYS.values() for k in ks if k not in takes and getattr(self, k) is not None]
        if wrong:
            verb = "does" if len(wrong) == 1 else "do"
            raise ValueError(f"{', '.join(wrong)} {verb} not go with kind = {self.kind!r}, "
                             f"which takes {', '.join(takes)}")
        needed = {"advected": ("velocity",), "rotating": ("rate",), "pulsing": ("amplitude", "period")}[self.kind]
        missing = [k for k in needed if getattr(self, k) is None]
        if missing:
            raise ValueError(f"kind = {self.kind!r} needs {' and '.join(missing)}")
        return self


class PuffSpec(_Strict):
    """``[field.puff]``: a Gaussian puff drifting in a uniform wind and spreading
    (`fieldscout.fields.Puff`)."""

    mass: Positive = 1.0
    diffusivity: Positive = 0.05
    wind: Pair = (0.0, 0.0)
    center: Pair = (0.0, 0.0)
    age: Positive = 1.0


class FieldSpec(_Strict):
    """``[field]``: a catalogue ``name``, an ``expression`` with ``bounds``, a raster ``file`` or a
    ``puff``; a ``motion`` makes any of them move."""

    name: str | None = None
    puff: PuffSpec | None = None
    motion: MotionSpec | None = None
    expression: str | None = None
    bounds: BoxT | None = None
    file: str | None = None
    values: str | None = None
    x: str | None = None
    y: str | None = None
    extent: BoxT | None = None
    variable: str | None = None
    band: Annotated[int, Field(ge=1)] | None = None
    crs: str | None = None
    source_crs: str | None = None
    time: int | str | None = None
    resampling: Literal["linear", "nearest", "cubic"] | None = None
    precision: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = None
    label: str | None = None
    units: str | None = None
    xy_units: str | None = None

    @model_validator(mode="after")
    def _one_source(self):
        given = [k for k in ("name", "expression", "file", "puff") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of name (a catalogue field, see `fieldscout fields`), expression "
                "(a formula in x, y and the time t, with bounds), file (a raster: GeoTIFF, NetCDF, .gwy, .sxm, "
                f".npz/.npy) or puff (a drifting Gaussian puff); got {given or 'none'}"
            )
        raster_keys = [k for k in ("values", "x", "y", "extent", "variable", "band", "crs", "source_crs", "time",
                                   "resampling", "precision") if getattr(self, k) is not None]  # fmt: skip
        if self.file is None and raster_keys:
            raise ValueError(f"{', '.join(raster_keys)} only go with file (a raster)")
        if self.expression is not None and self.bounds is None:
            raise ValueError("an expression needs bounds = [xmin, xmax, ymin, ymax]")
        if self.expression is None and self.puff is None and self.bounds is not None:
            raise ValueError("bounds only go with expression or puff (a raster's box is its axes; use [run] domain)")
        if self.name is not None and (self.units or self.xy_units or self.label):
            raise ValueError("a catalogue field has its own label and units")
        _check_box(self.bounds, "bounds")
        _check_box(self.extent, "extent")
        return self


class VehicleSpec(_Strict):
    """``[vehicle]``: the unicycle (``speed`` by default made for the domain: `fieldscout.defaults`)."""

    speed: Positive | None = None
    max_turn_rate: Positive | None = None


class SensorSpec(_Strict):
    """``[sensor]``: the point sensor (``rate`` by default made for the domain and the speed)."""

    rate: Positive | None = None
    noise_std: NonNegative = 0.0
    bias: float = 0.0
    dropout: Annotated[float, Field(ge=0, lt=1)] = 0.0
    quantum: NonNegative = 0.0
    seed: Annotated[int, Field(ge=0)] | None = None


class EstimatorSpec(_Strict):
    """``[estimator]``: the filter that estimates Y' from the samples."""

    kind: Literal["backward-difference", "least-squares"] = "backward-difference"
    window: Annotated[int, Field(ge=2, le=64)] | None = None

    @model_validator(mode="after")
    def _window(self):
        if self.kind == "backward-difference" and self.window not in (None, 2):
            raise ValueError("window goes with kind = \"least-squares\" (the backward difference uses 2 samples)")
        return self


class MissionSpec(_Strict):
    """``[mission]``: the plan, as ``text`` or a ``file``, and values of its ``let`` constants."""

    text: str | None = None
    file: str | None = None
    params: dict[str, float | list[float]] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _one_source(self):
        if (self.text is None) == (self.file is None):
            raise ValueError("give exactly one of text (the mission itself) or file (a .mdl path)")
        return self


class Ring(_Strict):
    """Robots evenly spaced on a circle."""

    kind: Literal["ring"]
    n: RobotCount
    radius: Positive
    center: Pair = (0.0, 0.0)
    heading: HeadingWord | float = "tangent"
    phase: float = 0.0
    seed: Annotated[int, Field(ge=0)] = 0


class Grid(_Strict):
    """Robots at the centres of an ``nx`` x ``ny`` division of a box."""

    kind: Literal["grid"]
    nx: PositiveInt
    ny: PositiveInt
    box: BoxT | None = None
    heading: Literal["random"] | float = 0.0
    seed: Annotated[int, Field(ge=0)] = 0

    @model_validator(mode="after")
    def _box(self):
        _check_box(self.box, "box")
        _robot_count(self.nx * self.ny)
        return self


class RandomStarts(_Strict):
    """Robots at uniformly random positions in a box."""

    kind: Literal["random"]
    n: RobotCount
    box: BoxT | None = None
    heading: Literal["random"] | float = "random"
    seed: Annotated[int, Field(ge=0)] = 0

    @model_validator(mode="after")
    def _box(self):
        _check_box(self.box, "box")
        return self


STARTS_KINDS = {"ring": Ring, "grid": Grid, "random": RandomStarts}


def _starts_tag(v: Any) -> str | None:
    if isinstance(v, Ring | Grid | RandomStarts):
        return v.kind
    if isinstance(v, dict):
        kind = v.get("kind")
        return kind if kind in STARTS_KINDS else "bad-kind"
    if isinstance(v, list | tuple):
        return "list"
    return "bad-kind"


class _BadKind(_Strict):
    kind: Literal["ring", "grid", "random"]


StartsT = Annotated[
    Annotated[list[Pose], Tag("list")]
    | Annotated[Ring, Tag("ring")]
    | Annotated[Grid, Tag("grid")]
    | Annotated[RandomStarts, Tag("random")]
    | Annotated[_BadKind, Tag("bad-kind")],
    Discriminator(_starts_tag),
]
#: union tags pydantic puts in error locations (removed when naming keys)
UNION_TAGS = {"list", "ring", "grid", "random", "bad-kind"}


class RunSpec(_Strict):
    """``[run]``: how long, from where, what to keep."""

    duration: Positive = 60.0
    start: Pose | None = None
    starts: StartsT | None = None
    domain: BoxT | None = None
    on_exit: Literal["stop", "continue"] = "stop"
    on_no_data: Literal["stop", "continue"] = "stop"
    record: str | int | None = None
    threads: PositiveInt | None = None

    @field_validator("record", mode="before")
    @classmethod
    def _record(cls, v):
        if v is None or (isinstance(v, int) and not isinstance(v, bool) and v >= 1) or v in RECORD_WORDS:
            return v
        hint = did_you_mean(v, RECORD_WORDS) if isinstance(v, str) else ""
        raise ValueError(
            f"record must be 'final', 'events', 'all' or a positive integer k (every k-th sample), got {v!r}{hint}"
        )

    @model_validator(mode="after")
    def _where(self):
        if (self.start is None) == (self.starts is None):
            raise ValueError(
                "give exactly one of start = [x, y, theta] (one robot) or starts (a list of [x, y, theta], "
                "or a [run.starts] table with kind = \"ring\", \"grid\" or \"random\")"
            )
        if isinstance(self.starts, list) and not self.starts:
            raise ValueError("starts is empty")
        _check_box(self.domain, "domain")
        return self


class ScenarioSpec(_Strict):
    """A whole scenario file."""

    title: str | None = None
    field: FieldSpec
    vehicle: VehicleSpec = Field(default_factory=VehicleSpec)
    sensor: SensorSpec = Field(default_factory=SensorSpec)
    estimator: EstimatorSpec = Field(default_factory=EstimatorSpec)
    mission: MissionSpec
    run: RunSpec


#: the model of each table (for "did you mean" among its keys); run.starts depends on its kind
TABLES: dict[tuple[str, ...], type[BaseModel]] = {
    (): ScenarioSpec,
    ("field",): FieldSpec,
    ("field", "motion"): MotionSpec,
    ("field", "puff"): PuffSpec,
    ("vehicle",): VehicleSpec,
    ("sensor",): SensorSpec,
    ("estimator",): EstimatorSpec,
    ("mission",): MissionSpec,
    ("run",): RunSpec,
}
