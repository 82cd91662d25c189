"""Layout of the ``pressure`` config section: shared keys flat, each solver's own keys in its subsection.

::

    pressure:
      solver: eos                  # or ppe
      beta: 0.97                   # shared keys (SHARED), flat; each solver keeps its own default when unset
      surface_depth: 0.5
      eos:                         # read only when solver is eos
        gamma: 7.0
        sound_speed_factor: 10.0
      ppe:                         # read only when solver is ppe
        relaxation: 0.5
        tolerance: 1.0e-8

so that ``--set pressure.solver=ppe`` on a WC-MPS config (or the reverse) needs no
other change. Before pydantic validates the section, :func:`normalise` checks
every subsection against its solver's ``Params`` (so a typo in the subsection of
the solver not chosen is still an error), puts the chosen solver's subsection
into the section itself and drops the others: the validated config, and the
resolved config written to the output file, stay flat (``config.pressure.gamma``).

A solver's own keys may also be given flat, as before subsections existed; a flat
key of a solver other than the chosen one is an error, and so is a key given both
flat and in the subsection. A subsection is named after a registered pressure
solver (third-party solvers get one too); its keys are the solver's ``Params``
fields except the shared ones, which are given flat only.

A dotted override (``--set``, a study's ``set`` or axis) replaces the value where
the config gives it (:func:`override_path`): ``--set pressure.gamma=5`` on a config
with ``pressure.eos.gamma`` sets the subsection's value.
"""

from __future__ import annotations

import json

from pydantic import ValidationError

from mpsframe.errors import ConfigError, allowed_text
from mpsframe.plugins import get_registry

#: keys that mean the same for every pressure solver: given flat under ``pressure:`` only
SHARED = ("beta", "surface_asymmetry", "surface_depth", "clip_negative")

SECTION, SELECTOR, DEFAULT = "pressure", "solver", "eos"


def _registry(registry=None):
    return registry or get_registry()


def _dump(value) -> str:
    return json.dumps(value, default=str)


def subsection_names(registry=None) -> list[str]:
    """Names of the per-solver subsections: the registered pressure solvers."""
    return list(_registry(registry).names("pressure"))


def own_keys(params_cls) -> list[str]:
    """The keys of a solver's subsection: its Params fields except the shared ones."""
    return sorted(k for k in getattr(params_cls, "model_fields", {}) if k not in SHARED)


def _check_subsection(name: str, sub, params_cls) -> dict:
    where = f"{SECTION}.{name}"
    if sub is None:
        return {}
    if not isinstance(sub, dict):
        raise ConfigError(f"{where}: given {_dump(sub)}; expected a mapping of the {name} solver's own settings")
    own = own_keys(params_cls)
    for key, value in sub.items():
        if key in SHARED:
            raise ConfigError(f"{where}.{key}: given {_dump(value)}; shared by the pressure solvers: "
                              f"give it flat, as {SECTION}.{key}")
        if key not in own:
            raise ConfigError(f"{where}.{key}: given {_dump(value)}; unknown key; allowed here: {', '.join(own)}")
    try:
        params_cls.model_validate(sub)
    except ValidationError as exc:
        # the subsection alone: keys required by the solver may be given flat
        errors = [e for e in exc.errors() if e["type"] != "missing"]
        if errors:
            err = errors[0]
            path = ".".join([where, *(str(p) for p in err["loc"])])
            raise ConfigError(f"{path}: given {_dump(err.get('input'))}; {allowed_text(err)}") from None
    return dict(sub)


def normalise(section: dict, registry=None) -> dict:
    """The ``pressure`` section with the chosen solver's subsection merged in and the others dropped.

    ``section`` is the raw mapping, its selector already set and registered;
    every subsection is checked against its solver's Params first (one-line
    :class:`ConfigError` naming the dotted key).
    """
    registry = _registry(registry)
    chosen = section.get(SELECTOR, DEFAULT)
    chosen_fields = set(getattr(registry.get("pressure", chosen).Params, "model_fields", {}))
    out = dict(section)
    merged = {}
    for name in subsection_names(registry):
        if name not in out or name in chosen_fields:
            continue
        sub = _check_subsection(name, out.pop(name), registry.get("pressure", name).Params)
        if name == chosen:
            merged = sub
    for key, value in merged.items():
        if key in out:
            raise ConfigError(f"{SECTION}.{chosen}.{key}: given {_dump(value)}; also given flat as {SECTION}.{key} "
                              f"({_dump(out[key])}): give it once")
        out[key] = value
    return out


def other_solver_hint(key: str, chosen: str, registry=None) -> str:
    """For an unknown flat key ``key`` of the pressure section: which other solvers take it (or "")."""
    registry = _registry(registry)
    owners = [n for n in subsection_names(registry) if n != chosen and key in own_keys(registry.get("pressure", n).Params)]
    if not owners:
        return ""
    return (f" ({key} is a setting of the {' and '.join(owners)} solver: give it as {SECTION}.{owners[0]}.{key}, "
            f"read only when {SECTION}.{SELECTOR} is {owners[0]})")


def override_path(data: dict, keys: list[str], registry=None) -> list[str]:
    """Where a dotted override of the pressure section goes (the keys of ``set_dotted``).

    ``pressure.<key>`` when the config gives ``key`` in a solver's subsection (and
    not flat) goes into that subsection (the chosen solver's, if several have it);
    ``pressure.<solver>.<key>`` when the config gives ``key`` flat (and not in that
    subsection) replaces the flat value, unless ``key`` is a shared one. Anything
    else is unchanged.
    """
    if len(keys) not in (2, 3) or keys[0] != SECTION:
        return keys
    section = data.get(SECTION)
    if not isinstance(section, dict):
        return keys
    names = subsection_names(registry)
    if len(keys) == 2:
        key = keys[1]
        if key in section or key in names or key == SELECTOR:
            return keys
        holders = [n for n in names if isinstance(section.get(n), dict) and key in section[n]]
        if len(holders) > 1:
            chosen = section.get(SELECTOR, DEFAULT)
            holders = [chosen] if chosen in holders else []
        return [SECTION, holders[0], key] if holders else keys
    name, key = keys[1], keys[2]
    if name in names and key in section and key not in SHARED:  # a shared key there stays an error
        sub = section.get(name)
        if not (isinstance(sub, dict) and key in sub):
            return [SECTION, key]
    return keys
