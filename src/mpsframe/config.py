"""Configuration: YAML -> validated, resolved SimulationConfig.

The top-level model is assembled from the registry: each component kind's
section is a discriminated union of the registered components' ``Params``
models, keyed by the section's selector (``scene.name``, ``kernel.name``,
``pressure.solver``, ``viscosity.model``). The ``pressure`` section takes the
chosen solver's own keys flat or in its subsection ``pressure.<solver>``
(:mod:`mpsframe.pressure.sections`). ``boundaries`` maps handler names to
their params; ``probes`` is a list of ``{name: ..., <params>}``.

Every error is reported as one :class:`ConfigError` line: the dotted path, the
value given and what is allowed.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any, Literal, Optional, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model

from mpsframe.plugins import UnknownComponentError, get_registry

SELECTORS = {"scene": ("scene", "name", "dam_break"), "kernel": ("kernel", "name", "spiky"),
             "pressure": ("pressure", "solver", "eos"), "viscosity": ("viscosity", "model", "newtonian")}


class ConfigError(ValueError):
    """A config problem, reported as one line naming the dotted key."""


class FluidParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    density: float = Field(1000.0, gt=0, description="reference density rho [kg m-3]")
    gravity: float = Field(9.81, ge=0, description="gravity magnitude [m s-2], along the negative vertical axis")


class TimeParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    end: float = Field(1.0, ge=0, description="end time [s]; 0 writes the initial frame only")
    courant: float = Field(0.2, gt=0, le=1.0, description="Courant number C in dt <= C l0 / u (seed eq. 3.18) and dt <= C l0 / c0")
    viscous_number: float = Field(0.1, gt=0, le=0.5, description="dt <= viscous_number rho l0**2 / mu_max")
    dt_max: Optional[float] = Field(None, gt=0, description="upper bound on dt [s]; default l0 / velocity scale")
    max_steps: Optional[int] = Field(None, ge=1, description="stop after this many steps (for benchmarks)")


class OutputParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    path: str = Field("out.nc", description="netCDF output file")
    every: float = Field(0.01, gt=0, description="output interval [s of simulated time]")
    variables: list[Literal["position", "velocity", "pressure", "number_density", "kind", "viscosity"]] = Field(
        default_factory=lambda: ["position", "velocity", "pressure", "number_density", "kind"],
        description="per-particle variables to write",
    )
    progress: bool = Field(True, description="show a progress bar on stderr")


class CollisionParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    enabled: bool = Field(False, description="pairwise collision of Koshizuka et al. (off by default)")
    distance: float = Field(0.5, gt=0, le=1.0, description="collision distance [multiples of spacing]")
    restitution: float = Field(0.2, ge=0, le=1.0, description="coefficient of restitution e")


class ShiftingParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    enabled: bool = Field(False, description="Fickian particle shifting after each step (off by default)")
    coefficient: float = Field(
        2.0, gt=0, le=10.0,
        description="A in dr_i = -A l0 |u|max dt <grad C>_i, i.e. A l0^2 CFL Ma with CFL = c0 dt/l0 and Ma = |u|max/c0 "
                    "(Skillen et al. 2013; Jandaghian & Shakibaeinia 2020: A = 2, range 1-6)")
    surface_threshold: float = Field(
        0.97, gt=0, le=1.0,
        description="particles with n* < this x n0 shift only tangentially to the free surface (Lind et al. 2012)")
    max_shift: float = Field(0.1, gt=0, le=0.5, description="largest shift of one step [spacings]")


class StabilisationParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    gradient: Literal["difference", "symmetric"] = Field(
        "difference",
        description="pressure-gradient numerator: difference p_j - p_hat_i (Koshizuka et al. 1998) or symmetric p_i + p_j (Oochi et al. 2010)",
    )
    gradient_correction: bool = Field(
        False,
        description="difference gradient with the corrective matrix of Khayyer & Gotoh (2011): exact for linear fields in truncated (free-surface) neighbourhoods")
    correction_min_det: float = Field(
        0.3, gt=0, lt=1,
        description="corrective matrix used only where det(A_i) > this x (n0/d)^d; the plain d/n0 normalisation elsewhere (scattered particles)")
    collision: CollisionParams = Field(default_factory=CollisionParams)
    artificial_viscosity: float = Field(
        0.1, ge=0, le=1.0,
        description="alpha of Monaghan's artificial viscosity (MPS form; acoustic damping; 0 = off)")
    shifting: ShiftingParams = Field(default_factory=ShiftingParams)


class ChecksParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    max_compression: float = Field(0.2, gt=0, description="fail when max n/n0 - 1 over fluid exceeds this")
    check_every: int = Field(1, ge=1, description="run the failure checks every this many steps")


def _component_section(kind: str, selector: str, registry):
    members = []
    for entry in registry.entries(kind):
        params = getattr(entry.component, "Params")
        model = create_model(
            f"{kind.capitalize()}_{entry.name}",
            __base__=params,
            **{selector: (Literal[entry.name], entry.name)},
        )
        model.__doc__ = (getattr(entry.component, "__doc__", None) or params.__doc__ or "").strip()
        members.append(model)
    if len(members) == 1:
        return members[0]
    from typing import Annotated

    return Annotated[Union[tuple(members)], Field(discriminator=selector)]


def build_model(registry=None):
    """The pydantic model of the whole config for the registered components."""
    registry = registry or get_registry()
    fields = {}
    for key, (kind, selector, default) in SELECTORS.items():
        fields[key] = (_component_section(kind, selector, registry), ...)
    bparams = {e.name: (Optional[e.component.Params], None) for e in registry.entries("boundary")}
    Boundaries = create_model("Boundaries", __config__=ConfigDict(extra="forbid"), **bparams)
    probe_models = [
        create_model(f"Probe_{e.name}", __base__=e.component.Params, name=(Literal[e.name], e.name))
        for e in registry.entries("probe")
    ]
    from typing import Annotated

    if probe_models:
        ProbeUnion = Annotated[Union[tuple(probe_models)], Field(discriminator="name")] if len(probe_models) > 1 else probe_models[0]
        fields["probes"] = (Optional[list[ProbeUnion]], None)
    fields.update(
        fluid=(FluidParams, Field(default_factory=FluidParams)),
        time=(TimeParams, Field(default_factory=TimeParams)),
        output=(OutputParams, Field(default_factory=OutputParams)),
        stabilisation=(StabilisationParams, Field(default_factory=StabilisationParams)),
        checks=(ChecksParams, Field(default_factory=ChecksParams)),
        boundaries=(Boundaries, Field(default_factory=Boundaries)),
        seed=(int, 0),
        threads=(Optional[int], Field(None, ge=1, description="numba threads for the hot loops (default: all cores, or NUMBA_NUM_THREADS)")),
    )
    return create_model("SimulationConfig", __config__=ConfigDict(extra="forbid"), **fields)


def set_dotted(data: dict, dotted: str, value) -> None:
    from mpsframe.pressure.sections import override_path

    keys = override_path(data, dotted.split("."))  # pressure.gamma into pressure.eos.gamma where the config has it
    cur = data
    for k in keys[:-1]:
        if not isinstance(cur.get(k), dict):
            cur[k] = {}
        cur = cur[k]
    cur[keys[-1]] = value


def parse_override(item: str):
    if "=" not in item:
        raise ConfigError(f"--set {item!r}: expected dotted.key=value")
    key, _, raw = item.partition("=")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return key.strip(), value


def _fmt_allowed(err) -> str:
    t = err["type"]
    ctx = err.get("ctx") or {}
    if t == "extra_forbidden":
        return "unknown key for the chosen component"
    if t == "literal_error":
        return f"allowed: {ctx.get('expected')}"
    if t == "missing":
        return "required key is missing"
    return err["msg"]


def _dotted(loc, raw: dict) -> str:
    parts = [str(p) for p in loc]
    # drop the discriminator tag pydantic inserts after a component section
    if len(parts) >= 2 and parts[0] in SELECTORS:
        kind, selector, _ = SELECTORS[parts[0]]
        if parts[1] == str((raw.get(parts[0]) or {}).get(selector)):
            parts.pop(1)
    if len(parts) >= 3 and parts[0] == "probes":
        parts.pop(2)
    return ".".join(parts)


def _allowed_keys(path: str, raw: dict, model, registry) -> list[str]:
    """The keys allowed beside the unknown key at dotted ``path`` (empty when unknown)."""
    parts = path.split(".")[:-1]
    if not parts:
        return sorted(model.model_fields)
    if parts[0] in SELECTORS:
        kind, selector, _ = SELECTORS[parts[0]]
        try:
            cls = registry.get(kind, (raw.get(parts[0]) or {}).get(selector)).Params
        except Exception:
            return []
        fields = [selector, *cls.model_fields]
        if parts[0] == "pressure":  # the per-solver subsections (mpsframe.pressure.sections)
            fields += [n for n in registry.names(kind) if n not in fields]
        rest = parts[1:]
    else:
        cls, fields, rest = model, None, parts
    for name in rest:
        field = getattr(cls, "model_fields", {}).get(name)
        ann = getattr(field, "annotation", None)
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            return []
        cls, fields = ann, None
    return sorted(fields if fields is not None else cls.model_fields)


def _format_validation_error(exc: ValidationError, raw: dict, model=None, registry=None) -> str:
    err = exc.errors()[0]
    path = _dotted(err["loc"], raw)
    given = err.get("input")
    if err["type"] == "missing":
        return f"{path}: {_fmt_allowed(err)}"
    allowed = _fmt_allowed(err)
    if err["type"] == "extra_forbidden" and model is not None:
        keys = _allowed_keys(path, raw, model, registry)
        if keys:
            allowed = f"unknown key; allowed here: {', '.join(keys)}"
        parts = path.split(".")
        if len(parts) == 2 and parts[0] == "pressure":  # a flat key of another solver
            from mpsframe.pressure.sections import other_solver_hint

            allowed += other_solver_hint(parts[1], (raw.get("pressure") or {}).get("solver"), registry)
    return f"{path}: given {json.dumps(given, default=str)}; {allowed}"


def validate_config(raw: dict, registry=None):
    """Validate a raw (nested dict) config; return the pydantic SimulationConfig."""
    registry = registry or get_registry()
    raw = copy.deepcopy(raw or {})
    if not isinstance(raw, dict):
        raise ConfigError(f"config: given {type(raw).__name__}; expected a mapping of sections")
    for key, (kind, selector, default) in SELECTORS.items():
        section = raw.get(key)
        if section is None:
            section = raw[key] = {}
        if not isinstance(section, dict):
            raise ConfigError(f"{key}: given {json.dumps(section, default=str)}; expected a mapping")
        section.setdefault(selector, default)
        try:
            registry.get(kind, section[selector])
        except UnknownComponentError as exc:
            raise ConfigError(
                f"{key}.{selector}: given {json.dumps(section[selector], default=str)}; registered {kind} components: {', '.join(exc.known)}"
            ) from None
    for i, probe in enumerate(raw.get("probes") or []):
        if isinstance(probe, dict) and probe.get("name") not in registry.names("probe"):
            raise ConfigError(
                f"probes.{i}.name: given {json.dumps(probe.get('name'))}; registered probes: {', '.join(registry.names('probe'))}"
            )
    from mpsframe.pressure.sections import normalise

    raw["pressure"] = normalise(raw["pressure"], registry)  # pressure.eos / pressure.ppe subsections
    model = build_model(registry)
    try:
        return model.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(_format_validation_error(exc, raw, model, registry)) from None


def load_yaml(path) -> dict:
    p = Path(path)
    if not p.exists():
        raise ConfigError(f"config file {str(p)!r} does not exist")
    try:
        data = yaml.safe_load(p.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {str(p)!r} is not valid YAML: {exc}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"config file {str(p)!r}: expected a mapping of sections")
    return data


def load_config(path=None, overrides=(), registry=None):
    """Load YAML (or the default dam break when ``path`` is None), apply ``--set`` overrides, validate."""
    raw = load_yaml(path) if path else default_raw()
    for item in overrides:
        key, value = item if isinstance(item, tuple) else parse_override(item)
        set_dotted(raw, key, value)
    return validate_config(raw, registry)


def default_raw() -> dict:
    """The default dam break: identical to the shipped configs/dam_break_wc.yaml
    (a test checks that both resolve to the same config)."""
    return {
        "scene": {"name": "dam_break"},
        "time": {"end": 0.54},
        "output": {"path": "dam_break_wc.nc", "every": 0.005},
    }


def json_schema(registry=None) -> dict:
    return build_model(registry).model_json_schema()
