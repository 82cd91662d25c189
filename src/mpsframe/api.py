"""The Python API: build a config, run it, watch it frame by frame, add components
from a script, compare runs.

``import mpsframe`` exposes these lazily (importing the package compiles nothing)::

    import mpsframe

    cfg = mpsframe.load_config("configs/dam_break_wc.yaml", **{"scene.particles_across": 10, "time.end": 0.1})
    ds = mpsframe.run(cfg, **{"output.path": None})    # an xarray.Dataset, no file written
    ds, result = mpsframe.run(cfg, return_result=True)  # the RunResult too (status, steps, timings, path)

Every config problem raises :class:`mpsframe.errors.ConfigError` with the one-line
message ``mpsframe run`` prints (the dotted key, the value given, what is allowed).
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping

from mpsframe.errors import ConfigError
from mpsframe.hookspecs import hookimpl

__all__ = ["load_config", "run", "register", "register_component", "compare"]


# ---------------------------------------------------------------------------
# Configs
# ---------------------------------------------------------------------------
def _raw_config(source) -> dict:
    """The raw (nested dict) config of ``source``: None, a YAML path, a mapping or a config."""
    from pydantic import BaseModel

    from mpsframe.config import default_raw, load_yaml

    if source is None:
        return default_raw()
    if isinstance(source, (str, os.PathLike)):
        return load_yaml(source)
    if isinstance(source, Mapping):
        return copy.deepcopy(dict(source))
    if isinstance(source, BaseModel):  # a config from load_config: every key as validated
        return _config_raw(source)
    raise ConfigError(f"config: given a {type(source).__name__}; expected a YAML file path, a mapping of sections, "
                      "a config from mpsframe.load_config, or None (the default dam break)")


def _config_raw(config) -> dict:
    """The raw form of a validated config, the chosen solver's own keys back in their
    subsection (``pressure.eos``), so that an override may swap the solver."""
    from mpsframe.config_sections import own_keys
    from mpsframe.plugins import get_registry

    raw = config.model_dump(mode="json")
    if raw["scene"].get("particles_across") is not None:  # its spacing is in scene.spacing: a later spacing wins
        raw["scene"].pop("particles_across")
    pressure = raw["pressure"]
    solver = pressure["solver"]
    own = own_keys(get_registry().get("pressure", solver).Params)
    pressure[solver] = {k: pressure.pop(k) for k in own if k in pressure}
    return raw


def _apply(raw: dict, key: str, value) -> None:
    """Set ``key`` (dotted) to ``value``; a non-empty mapping is merged key by key."""
    from mpsframe.config import set_dotted

    if isinstance(value, Mapping) and value:
        for k, v in value.items():
            _apply(raw, f"{key}.{k}", v)
    else:
        set_dotted(raw, key, copy.deepcopy(value))


def _overridden_raw(source, overrides: dict) -> dict:
    raw = _raw_config(source)
    for key, value in overrides.items():
        _apply(raw, key, value)
    return raw


def load_config(source=None, /, **overrides):
    """A validated config.

    Parameters
    ----------
    source : str, Path, dict, config or None
        A YAML file, a mapping of sections (as the YAML would hold), a config from
        an earlier ``load_config``, or None for the default case (the Martin &
        Moyce dam break, as ``mpsframe run`` without a file).
    **overrides
        Keys to change, by dotted path (``**{"scene.spacing": 0.005}``, as
        ``--set``) or by section (``time={"end": 0.1}``; a mapping is merged into
        the section, key by key).

    Returns
    -------
    SimulationConfig
        The pydantic model of the config; ``cfg.scene.spacing`` etc.

    Raises
    ------
    ConfigError
        One line: the dotted key, the value given and what is allowed.
    """
    from mpsframe.config import validate_config

    return validate_config(_overridden_raw(source, overrides))


# ---------------------------------------------------------------------------
# Runs
# ---------------------------------------------------------------------------
class _FrameCallback:
    """A pluggy plugin for one run: calls ``callback(sim, frame)`` after each frame;
    ``False`` asks the run to stop (it ends after that frame, file complete). An
    exception in the callback stops the run the same way and is raised after it."""

    def __init__(self, sim, callback):
        self.sim, self.callback = sim, callback
        self.error = None

    @hookimpl
    def mpsframe_frame_written(self, simulation, frame):
        if simulation is not self.sim or self.error is not None:
            return
        try:
            stop = self.callback(simulation, frame) is False
        except Exception as exc:  # raised to the caller once the output is closed
            self.error, stop = exc, True
        if stop:
            simulation.request_stop("callback")


def run(config=None, *, callback=None, progress: bool = False, return_result: bool = False, **overrides):
    """Run a config and return its output as an ``xarray.Dataset``.

    Parameters
    ----------
    config : str, Path, dict, config or None
        As the ``source`` of :func:`load_config` (None: the default dam break).
    callback : callable(sim, frame), optional
        Called after every output frame is written (frame 0 is the initial
        state, written before the first step, and is not reported) with the
        :class:`~mpsframe.simulation.Simulation` (``sim.time``, ``sim.state.position``,
        ``sim.state.velocity``, ...) and the frame number. Returning ``False``
        stops the run there: the output ends with that frame, status "completed".
    progress : bool
        Show the progress bar on stderr.
    return_result : bool
        Return ``(dataset, result)``: the :class:`~mpsframe.simulation.RunResult`
        (status, steps, simulated time, wall and set-up time, particles, path) too.
    **overrides
        Config keys to change, as in :func:`load_config`. ``**{"output.path": None}``
        runs in memory: no file is kept, the dataset holds every frame.

    Returns
    -------
    xarray.Dataset, or (xarray.Dataset, RunResult) with ``return_result``
        The output file's contents (for a file run opened lazily from the file).

    Raises
    ------
    ConfigError
        A bad config or output path, before anything runs.
    NumericalFailure
        The run went unstable; ``exc.result`` is its RunResult, the frames so far are in the file.
    """
    from mpsframe.config import check_output_path, validate_config
    from mpsframe.simulation import Simulation

    cfg = validate_config(_overridden_raw(config, overrides))
    check_output_path(cfg.output.path)
    sim = Simulation(cfg)
    plugin = None
    if callback is not None:
        plugin = _FrameCallback(sim, callback)
        sim.registry.pm.register(plugin)
    try:
        result = sim.run(progress=progress)
    finally:
        if plugin is not None:
            sim.registry.pm.unregister(plugin)
    if plugin is not None and plugin.error is not None:
        raise plugin.error
    ds = result.dataset  # in memory: the data; a file run: opened lazily through mpsframe.io.reader
    return (ds, result) if return_result else ds


# ---------------------------------------------------------------------------
# Components defined in a script
# ---------------------------------------------------------------------------
def register_component(kind: str, component, *, name: str | None = None, replace: bool = False):
    """Add a component to this process's registry, as a plugin would.

    The component is then listed by ``mpsframe plugins`` (``mpsframe.cli.main(["plugins"])``)
    and usable by name in configs of this process, e.g. ``probes: [{name: mine}]``.

    Parameters
    ----------
    kind : str
        One of :data:`mpsframe.plugins.KINDS` (``scene``, ``probe``, ``kernel``, ...).
    component : class or Kernel
        A component class with ``name`` and ``Params`` (subclass of the base of its
        kind in :mod:`mpsframe.components`), or a :class:`mpsframe.kernels.Kernel`.
    name : str, optional
        Registered name; default ``component.name`` (set on the class when given).
    replace : bool
        Replace a component of that name registered from a script before (re-running
        a notebook cell); built-in and installed plugin components are never replaced.

    Returns
    -------
    The component, so that this works as a decorator too (see :func:`register`).
    """
    from mpsframe.plugins import get_registry

    if name is not None:
        component.name = name
    get_registry().add_runtime(kind, component, replace=replace)
    return component


def register(kind: str, name: str | None = None, *, replace: bool = False):
    """Class decorator: ``@mpsframe.register("probe", "mine")`` registers the class
    as ``register_component(kind, cls, name=name, replace=replace)`` does."""

    def deco(component):
        return register_component(kind, component, name=name, replace=replace)

    return deco


# ---------------------------------------------------------------------------
# Comparing runs
# ---------------------------------------------------------------------------
def compare(*runs, labels=None, reference=None, series=None, out=None):
    """Overlay the probe series several runs have in common, against the reference data
    of their scene, and tabulate the errors (see :mod:`mpsframe.analysis.compare`).

    Parameters
    ----------
    *runs : str, Path or xarray.Dataset
        Output files or datasets of :func:`run`.
    labels : list of str, optional
        One per run; default the file stems (``run 1``, ... for datasets).
    reference : str or Path, optional
        A two-column CSV (header row, then x, y) in the chart's variables of
        ``series`` (for the dam-break front: T and Z), replacing the built-in one.
    series : str, optional
        The probe variable the CSV reference belongs to (default the first common one).
    out : str or Path, optional
        Save the figure there (``.png``, ``.svg``, ``.pdf``).

    Returns
    -------
    Comparison
        ``.table`` (pandas.DataFrame: run, series, reference, RMS and mean signed
        error, points), ``.figure`` (matplotlib Figure), ``.series`` compared.
    """
    from mpsframe.analysis.compare import compare_runs

    return compare_runs(list(runs), labels=labels, reference=reference, series=series, out=out)
