"""Configuration: YAML -> validated, resolved SimulationConfig.

The top-level model is assembled from the registry: each component kind's
section is a discriminated union of the registered components' ``Params``
models, keyed by the section's selector (``scene.name``, ``kernel.name``,
``pressure.solver``, ``viscosity.model``). The ``pressure`` section takes the
chosen solver's own keys flat or in its subsection ``pressure.<solver>``
(:mod:`mpsframe.config_sections`). ``boundaries`` maps handler names to
their params; ``probes`` is a list of ``{name: ..., <params>}``.

Every error is reported as one :class:`ConfigError` line: the dotted path, the
value given and what is allowed.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Annotated, Literal, Optional, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model

from mpsframe.errors import ConfigError, UnknownComponentError, allowed_text
from mpsframe.fractional_step import FractionalStep
from mpsframe.plugins import get_registry
from mpsframe.config_sections import normalise as normalise_pressure
from mpsframe.config_sections import other_solver_hint, override_path
from mpsframe.stabilisation.collision import CollisionParams
from mpsframe.stabilisation.shifting import ShiftingParams

SELECTORS = {"scene": ("scene", "name", "dam_break"), "kernel": ("kernel", "name", "spiky"),
             "pressure": ("pressure", "solver", "eos"), "viscosity": ("viscosity", "model", "newtonian"),
             "turbulence": ("turbulence", "model", "none")}


#: top-level lists of components, each entry ``{name: ..., <params>}``
LISTS = {"probes": "probe", "stabilisers": "stabiliser"}
#: stabilisers that the ``stabilisation`` section switches on by its older keys
LEGACY_STABILISERS = ("artificial_viscosity", "collision", "shifting")


class FluidParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    density: float = Field(1000.0, gt=0, description="reference density rho [kg m-3]")
    gravity: float = Field(9.81, ge=0, description="gravity magnitude [m s-2], along the negative vertical axis")


class TimeParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    end: float = Field(1.0, ge=0, description="end time [s]; 0 writes the initial frame only")
    courant: float = Field(0.2, gt=0, le=1.0, description="Courant number C in dt <= C l0 / u (seed eq. 3.18) and dt <= C l0 / c0")
    viscous_number: float = Field(0.1, gt=0, le=0.5, description="dt <= viscous_number rho l0**2 / mu_max")
    dt_max: Optional[float] = Field(None, gt=0, description="upper bound on dt [s]; default l0 / velocity scale")
    max_steps: Optional[int] = Field(None, ge=1, description="stop after this many steps (for benchmarks): the run "
                                                             "then ends before time.end, its last frame the last output time reached")


class OutputParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    path: Optional[str] = Field(
        "out.nc", description="netCDF output file; null: an in-memory run (the Python result holds the dataset, no file)")
    overwrite: bool = Field(False, description="replace an existing output file (mpsframe run --overwrite); "
                                               "otherwise a run refuses to start when output.path exists")
    every: float = Field(0.01, gt=0, description="output interval [s of simulated time]; the last frame is at time.end")
    variables: list[str] = Field(
        default_factory=lambda: ["position", "velocity", "pressure", "number_density", "kind"],
        description="per-particle variables to write: those the chosen components declare (mpsframe plugins lists them)",
    )
    kinds: list[Literal["fluid", "wall", "ghost", "storage"]] = Field(
        default_factory=lambda: ["fluid", "wall", "ghost", "storage"],
        description="particle kinds whose per-particle values are written at every frame; the other kinds' pressure, "
                    "number density, ... are written at frame 0 only (positions, velocities and kinds stay exact)")
    compression: Literal["zlib", "zstd", "none"] = Field(
        "zlib", description="netCDF compression of the per-particle variables: zlib (readable everywhere), "
                            "zstd (needs the HDF5 zstd filter to read), none")
    compression_level: int = Field(1, ge=1, le=9, description="compression level (1 fastest, 9 smallest)")
    progress: bool = Field(True, description="show a progress bar on stderr")


class CollisionSection(CollisionParams):
    enabled: bool = Field(False, description="pairwise collision of Koshizuka et al. (off by default)")


class ShiftingSection(ShiftingParams):
    enabled: bool = Field(False, description="Fickian particle shifting after each step (off by default)")


class StabilisationParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    gradient: str = Field(
        "difference",
        description="pressure-gradient form (a registered gradient component): difference p_j - p_hat_i (Koshizuka et al. 1998), "
                    "corrected (difference with the corrective matrix of Khayyer & Gotoh 2011) or symmetric p_i + p_j (Oochi et al. 2010)",
    )
    gradient_correction: bool = Field(
        False,
        description="older spelling of gradient: corrected (the difference gradient with the corrective matrix of Khayyer & Gotoh 2011)")
    correction_min_det: float = Field(
        0.3, gt=0, lt=1,
        description="corrective matrix used only where det(A_i) > this x (n0/d)^d; the plain d/n0 normalisation elsewhere (scattered particles)")
    collision: CollisionSection = Field(default_factory=CollisionSection)
    artificial_viscosity: float = Field(
        0.1, ge=0, le=1.0,
        description="alpha of Monaghan's artificial viscosity (MPS form; acoustic damping; 0 = off)")
    shifting: ShiftingSection = Field(default_factory=ShiftingSection)


class ChecksParams(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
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
    return Annotated[Union[tuple(members)], Field(discriminator=selector)]


def build_model(registry=None):
    """The pydantic model of the whole config for the registered components."""
    registry = registry or get_registry()
    fields = {}
    for key, (kind, selector, default) in SELECTORS.items():
        fields[key] = (_component_section(kind, selector, registry), ...)
    bparams = {e.name: (Optional[e.component.Params], None) for e in registry.entries("boundary")}
    Boundaries = create_model("Boundaries", __config__=ConfigDict(extra="forbid"), **bparams)
    for key, kind in LISTS.items():
        models = [create_model(f"{kind.capitalize()}_{e.name}", __base__=e.component.Params, name=(Literal[e.name], e.name))
                  for e in registry.entries(kind)]
        if models:
            union = Annotated[Union[tuple(models)], Field(discriminator="name")] if len(models) > 1 else models[0]
            fields[key] = (Optional[list[union]], None)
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
    """Set ``data[a][b]... = value`` for ``dotted = "a.b..."``; a numeric key indexes a list
    (``stabilisers.0.epsilon``), other missing levels are created as mappings."""
    keys = override_path(data, dotted.split("."))  # pressure.gamma into pressure.eos.gamma where the config has it
    cur = data
    for k, nxt in zip(keys[:-1], keys[1:]):
        if type(cur) is list:
            idx = _list_index(cur, k, dotted)
            cur = cur[idx]
            continue
        child = cur.get(k)
        if type(child) is list and nxt.isdigit():
            cur = child
            continue
        if type(child) is not dict:
            cur[k] = {}
        cur = cur[k]
    last = keys[-1]
    if type(cur) is list:
        cur[_list_index(cur, last, dotted)] = value
    else:
        cur[last] = value


def _list_index(items: list, key: str, dotted: str) -> int:
    if not key.isdigit() or int(key) >= len(items):
        raise ConfigError(f"--set {dotted}: {key!r} is not an index of a list of {len(items)} entries")
    return int(key)


def parse_override(item: str):
    if "=" not in item:
        raise ConfigError(f"--set {item!r}: expected dotted.key=value")
    key, _, raw = item.partition("=")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return key.strip(), value


def _dotted(loc, raw: dict) -> str:
    parts = [str(p) for p in loc]
    # drop the discriminator tag pydantic inserts after a component section
    if len(parts) >= 2 and parts[0] in SELECTORS:
        kind, selector, _ = SELECTORS[parts[0]]
        if parts[1] == str((raw.get(parts[0]) or {}).get(selector)):
            parts.pop(1)
    if len(parts) >= 3 and parts[0] in LISTS:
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
        if parts[0] == "pressure":  # the per-solver subsections (mpsframe.config_sections)
            fields += [n for n in registry.names(kind) if n not in fields]
        rest = parts[1:]
    elif parts[0] in LISTS and len(parts) >= 2 and parts[1].isdigit():
        items = raw.get(parts[0]) or []
        item = items[int(parts[1])] if int(parts[1]) < len(items) else {}
        try:
            cls = registry.get(LISTS[parts[0]], item.get("name")).Params
        except Exception:
            return []
        fields, rest = ["name", *cls.model_fields], parts[2:]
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
        return f"{path}: {allowed_text(err)}"
    if err["type"] == "value_error":  # a model validator's "key: what is wrong" (pydantic prefixes "Value error, ")
        return _format_value_error(err, path, given)
    allowed = allowed_text(err)
    if err["type"] == "extra_forbidden" and model is not None:
        keys = _allowed_keys(path, raw, model, registry)
        if keys:
            allowed = f"unknown key; allowed here: {', '.join(keys)}"
        parts = path.split(".")
        if len(parts) == 2 and parts[0] == "pressure":  # a flat key of another solver
            allowed += other_solver_hint(parts[1], (raw.get("pressure") or {}).get("solver"), registry)
    return f"{path}: given {json.dumps(given, default=str)}; {allowed}"


def _format_value_error(err: dict, path: str, given) -> str:
    """``path.key: given <value>; <what is allowed>`` from a model validator's message
    ``"key: what is allowed"`` (``given`` the section the validator checked)."""
    ctx = err.get("ctx") or {}
    msg = str(ctx.get("error") or err["msg"]).removeprefix("Value error, ")
    key, sep, rest = msg.partition(": ")
    if sep and path and key.startswith(f"{path}.") and " " not in key:  # the message names its dotted key
        return msg
    if sep and key.isidentifier() and isinstance(given, dict):
        path, msg = f"{path}.{key}" if path else key, rest
        if not rest.startswith("given "):
            msg = f"given {json.dumps(given.get(key), default=str)}; {rest}"
        return f"{path}: {msg}"
    return f"{path}: given {json.dumps(given, default=str)}; {msg}"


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
        if not isinstance(section[selector], str):
            raise ConfigError(f"{key}.{selector}: given {json.dumps(section[selector], default=str)}; "
                              f"registered {kind} components: {', '.join(registry.names(kind))}")
        try:
            registry.get(kind, section[selector])
        except UnknownComponentError as exc:
            raise ConfigError(
                f"{key}.{selector}: given {json.dumps(section[selector], default=str)}; registered {kind} components: {', '.join(exc.known)}"
            ) from None
    for key, kind in LISTS.items():
        items = raw.get(key)
        if items is not None and not isinstance(items, list):
            raise ConfigError(f"{key}: given {json.dumps(items, default=str)}; expected a list of {{name: ..., <params>}}")
        for i, item in enumerate(items or []):
            if not isinstance(item, dict) or not isinstance(item.get("name"), str) or item["name"] not in registry.names(kind):
                given = item.get("name") if isinstance(item, dict) else item
                raise ConfigError(f"{key}.{i}.name: given {json.dumps(given, default=str)}; registered {kind} components: "
                                  f"{', '.join(registry.names(kind))}")
    raw["pressure"] = normalise_pressure(raw["pressure"], registry)  # pressure.eos / pressure.ppe subsections
    model = build_model(registry)
    try:
        cfg = model.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(_format_validation_error(exc, raw, model, registry)) from None
    _check_choices(cfg, registry)
    return cfg


def gradient_choice(config) -> str:
    """The registered gradient form a config chooses (``gradient_correction`` is the older
    spelling of ``gradient: corrected``)."""
    stab = config.stabilisation
    return "corrected" if stab.gradient == "difference" and stab.gradient_correction else stab.gradient


def stabiliser_choices(config, registry=None) -> list:
    """(config key, name, params) of the stabilisers a config chooses, in step order:
    those of the older ``stabilisation`` keys (artificial viscosity, collision,
    shifting), then the ``stabilisers`` list."""
    registry = registry or get_registry()
    stab = config.stabilisation
    listed = [s.name for s in (config.stabilisers or [])]
    out = []
    if stab.artificial_viscosity > 0.0 and "artificial_viscosity" not in listed:
        cls = registry.get("stabiliser", "artificial_viscosity")
        out.append(("stabilisation.artificial_viscosity", cls.name, cls.Params(alpha=stab.artificial_viscosity)))
    for key in ("collision", "shifting"):
        section = getattr(stab, key)
        if section.enabled:
            cls = registry.get("stabiliser", key)
            out.append((f"stabilisation.{key}", cls.name, cls.Params(**section.model_dump(exclude={"enabled"}))))
    for i, item in enumerate(config.stabilisers or []):
        cls = registry.get("stabiliser", item.name)
        out.append((f"stabilisers.{i}", item.name, cls.Params(**item.model_dump(exclude={"name"}))))
    return out


def particle_variable_names(config, registry=None) -> list[str]:
    """The per-particle output variables that the components a config chooses declare."""
    registry = registry or get_registry()
    classes = [FractionalStep]
    for key in ("scene", "pressure", "viscosity", "turbulence"):
        kind, selector, _ = SELECTORS[key]
        classes.append(registry.get(kind, getattr(getattr(config, key), selector)))
    classes.append(registry.get("gradient", gradient_choice(config)))
    classes += [registry.get("boundary", name) for name in type(config.boundaries).model_fields
                if getattr(config.boundaries, name) is not None]
    classes += [registry.get("stabiliser", name) for _, name, _ in stabiliser_choices(config, registry)]
    classes += [registry.get("probe", p.name) for p in (config.probes or [])]
    names = []
    for cls in classes:
        names += [v.name for v in cls.particle_variables if v.name not in names]
    return names


def _check_choices(cfg, registry) -> None:
    """The checks that need the registry after the schema: component names in free
    string keys, one spelling per stabiliser, output variables someone declares."""
    stab = cfg.stabilisation
    grads = registry.names("gradient")
    if stab.gradient not in grads:
        raise ConfigError(f"stabilisation.gradient: given {json.dumps(stab.gradient)}; registered gradient components: {', '.join(grads)}")
    if stab.gradient_correction and stab.gradient != "difference":
        raise ConfigError(f"stabilisation.gradient_correction: given true with stabilisation.gradient {json.dumps(stab.gradient)}; "
                          "the corrective matrix applies to the difference form only: use gradient: corrected")
    listed = [s.name for s in (cfg.stabilisers or [])]
    for name in LEGACY_STABILISERS:
        if listed.count(name) > 1:
            raise ConfigError(f"stabilisers: given {name!r} {listed.count(name)} times; list each stabiliser once")
        legacy = getattr(stab, name)
        on = (name in stab.model_fields_set and legacy > 0) if name == "artificial_viscosity" else legacy.enabled
        if name in listed and on:
            raise ConfigError(f"stabilisation.{name}: given {json.dumps(legacy if name == 'artificial_viscosity' else True)} "
                              f"and {name!r} in stabilisers; choose it in one place")
    allowed = particle_variable_names(cfg, registry)
    for i, name in enumerate(cfg.output.variables):
        if name not in allowed:
            raise ConfigError(f"output.variables.{i}: given {json.dumps(name)}; allowed with the chosen components: {', '.join(allowed)}")


#: ``json_schema_extra`` flag of a component's Params field that names a file: a relative
#: path written in a config file is read relative to that file's folder
FILE_FIELD = "file"


def resolve_file_paths(raw: dict, folder, registry=None) -> dict:
    """Make the relative file paths of a raw config absolute, relative to ``folder``.

    A file path is a string key of the section of a component chosen by a selector
    (``scene``, ``pressure``, ...) whose field in that component's ``Params`` has
    ``json_schema_extra={"file": True}`` (e.g. ``scene.path`` of the ``particles``
    scene), also inside the section's nested models, lists and mappings of models
    (``scene.solids.<name>.mesh.path`` of the ``geometry`` scene). Other sections,
    unknown components and non-string values are left as they are (validation
    reports them). Changes ``raw`` in place and returns it.
    """
    registry = registry or get_registry()
    for key, (kind, selector, default) in SELECTORS.items():
        section = raw.get(key)
        if not isinstance(section, dict):
            continue
        try:
            params = registry.get(kind, section.get(selector, default)).Params
        except (UnknownComponentError, TypeError):
            continue
        _resolve_files(section, params, folder)
    return raw


def _resolve_files(section: dict, model, folder) -> None:
    """The file fields of ``model`` in the mapping ``section`` made absolute, recursively."""
    import os

    for name, field in model.model_fields.items():
        value = section.get(name)
        extra = field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}
        if extra.get(FILE_FIELD) and isinstance(value, str) and value and not os.path.isabs(value):
            section[name] = os.path.abspath(os.path.join(folder, value))
        elif isinstance(value, (dict, list)):
            for sub, item in _nested_models(field.annotation, value):
                _resolve_files(item, sub, folder)


def _nested_models(annotation, value):
    """(model, mapping) pairs of the models that ``annotation`` nests in ``value``: a model
    (or an optional one), a list of them, a mapping of names to them."""
    import types
    import typing

    while typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        for member in typing.get_args(annotation):
            yield from _nested_models(member, value)
    elif isinstance(annotation, type) and issubclass(annotation, BaseModel):
        if isinstance(value, dict):
            yield annotation, value
    elif origin is list and isinstance(value, list):
        (item,) = typing.get_args(annotation) or (None,)
        for v in value:
            yield from _nested_models(item, v)
    elif origin is dict and isinstance(value, dict):
        args = typing.get_args(annotation)
        for v in value.values():
            yield from _nested_models(args[1] if len(args) == 2 else None, v)


def load_yaml(path) -> dict:
    """The raw config (nested dict) of a YAML file; every problem with the file is
    one :class:`ConfigError` line naming the file. Relative file paths of the
    config (:func:`resolve_file_paths`) become absolute, relative to the file's folder."""
    p = Path(path)
    name = str(p)
    if not p.exists():
        raise ConfigError(f"config file {name!r} does not exist")
    if p.is_dir():
        raise ConfigError(f"config file {name!r} is a directory; expected a YAML file")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"config file {name!r} is not a text file (not UTF-8); expected a YAML file") from None
    except OSError as exc:
        raise ConfigError(f"config file {name!r} cannot be read: {exc.strerror or exc}") from None
    if not text.strip() or all(not l.strip() or l.lstrip().startswith("#") for l in text.splitlines()):
        raise ConfigError(f"config file {name!r} is empty; expected a mapping of sections "
                          "(run `mpsframe run` without a file for the default dam break)")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {name!r} is not valid YAML: {_yaml_problem(exc)}") from None
    if not isinstance(data, dict):
        given = json.dumps(data, default=str)
        raise ConfigError(f"config file {name!r}: given {given[:60]}; expected a mapping of sections")
    return resolve_file_paths(data, p.parent)


def _yaml_problem(exc) -> str:
    """One line of a YAML error: where and what (PyYAML spreads it over several lines)."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    context = getattr(exc, "context", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    what = f"{problem} ({context})" if context else problem
    return where + " ".join(what.split())


def check_output_path(path) -> None:
    """Raise a one-line :class:`ConfigError` on ``output.path`` when the file cannot be
    created there (missing or unwritable folder, a directory of that name); None is an
    in-memory run and passes."""
    if path is None:
        return
    import os

    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    given = json.dumps(str(path))
    if p.is_dir():
        raise ConfigError(f"output.path: given {given}, which is a directory; expected a file name such as {str(p / 'out.nc')!r}")
    if not folder.exists():
        raise ConfigError(f"output.path: given {given}; the folder {str(folder)!r} does not exist (create it first)")
    if not folder.is_dir():
        raise ConfigError(f"output.path: given {given}; {str(folder)!r} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ConfigError(f"output.path: given {given}; no permission to write there")


def load_config(path=None, overrides=(), registry=None):
    """Load YAML (or the default dam break when ``path`` is None), apply ``--set`` overrides, validate."""
    raw = load_yaml(path) if path else default_raw()
    apply_overrides(raw, overrides)
    return validate_config(raw, registry)


def apply_overrides(raw: dict, overrides) -> dict:
    """Apply ``--set`` overrides (``"key=value"`` strings or ``(key, value)`` pairs) to a raw config."""
    for item in overrides:
        key, value = item if isinstance(item, tuple) else parse_override(item)
        set_dotted(raw, key, value)
    return raw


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


#: config keys that may change at a restart without a warning
RESTART_FREE_KEYS = ("time.end", "time.max_steps", "output.", "derived.")


def _flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def config_differences(old: dict, new: dict) -> list[str]:
    """Dotted keys whose values differ between two resolved configs, apart from
    those a continuation may change freely (end time, output settings)."""
    a, b = _flatten(old), _flatten(new)
    out = []
    for key in sorted(set(a) | set(b)):
        if any(key == f or (f.endswith(".") and key.startswith(f)) for f in RESTART_FREE_KEYS):
            continue
        if a.get(key) != b.get(key):
            out.append(f"{key}: {json.dumps(a.get(key))} -> {json.dumps(b.get(key))}")
    return out
