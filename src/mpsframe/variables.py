"""Declarations of output variables: whoever produces a variable declares it.

Four scopes:

- per particle (``scope="particle"``): written at every frame with dims
  ``(time, particle, *dims)``; chosen with ``output.variables`` unless
  ``always`` is set;
- per frame (``scope="frame"``): a probe's or boundary's sampled value, dims
  ``(time, *dims)`` with the sizes (and optional coordinate values) in ``sizes``;
- per step statistic (``scope="step"``): a scalar per frame that summarises the
  steps since the previous frame (the CG iteration counts of a solver, the
  largest shift), dims ``(time,)``;
- time series (``scope="series"``): values a component samples on its own
  clock (a sensor every step or every given seconds), dims ``(series, *dims)``
  where ``series`` names the series' own unlimited time dimension (a
  coordinate variable of the same name holds the sample times [s]); the
  component hands its buffered samples to the writer at every frame
  (:meth:`mpsframe.components.Component.drain_series`).

The netCDF writer, the restart reader and the validation of
``output.variables`` iterate over these declarations; no variable name is
written into the core.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Variable:
    """One output variable.

    Attributes
    ----------
    name : str
        netCDF variable name.
    units : str or None
        CF units string (``"m s-1"``, ``"Pa"``, ``"1"`` for dimensionless); None for flags.
    long_name : str
        CF long_name.
    dims : tuple of str
        Trailing dimensions after ``time`` (and ``particle``), e.g. ``("dim",)``.
    dtype : str
        netCDF type code (``"f8"``, ``"i1"``, ``"i8"``).
    scope : str
        ``"particle"``, ``"frame"`` or ``"step"``.
    always : bool
        Per-particle only: written whether or not ``output.variables`` names it
        (e.g. the effective viscosity of a non-Newtonian model).
    state_array : bool
        Per-particle only: the values are the component's ``state.extra`` array of
        the same name (so a restart reads it back from this variable).
    sizes : dict
        Per-frame and series: ``{dim: size}`` of the trailing dimensions.
    coords : dict
        Per-frame and series: ``{dim: (values, attrs)}``, coordinate variables to
        write once with their dimension (e.g. the heights of a velocity profile;
        strings for names, e.g. the names of sensing points). Series only, also
        ``{name: (dims, values, attrs)}``: a static variable over other
        dimensions, written once (e.g. the positions of the sensing points over
        ``(point, dim)``).
    attrs : dict
        Further CF attributes (``flag_values``, ``flag_meanings``, ...).
    series : str
        Series only: the name of the series' own time dimension (and of its
        coordinate variable of sample times); the variables of one series share it.
    """

    name: str
    units: str | None = None
    long_name: str = ""
    dims: tuple = ()
    dtype: str = "f8"
    scope: str = "particle"
    always: bool = False
    state_array: bool = False
    sizes: dict = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)
    coords: dict = field(default_factory=dict)
    series: str = ""

    def cf_attrs(self) -> dict:
        """The attributes to write: units (when set), long_name, then ``attrs``."""
        out = {}
        if self.units is not None:
            out["units"] = self.units
        if self.long_name:
            out["long_name"] = self.long_name
        out.update(self.attrs)
        return out


def particle(name, units, long_name, dims=(), dtype="f8", always=False, state_array=False, **attrs) -> Variable:
    """A per-particle variable (see :class:`Variable`)."""
    return Variable(name, units, long_name, tuple(dims), dtype, "particle", always, state_array, {}, attrs)


def step(name, units, long_name, dtype="f8", **attrs) -> Variable:
    """A per-step statistic reported at every frame (see :class:`Variable`)."""
    return Variable(name, units, long_name, (), dtype, "step", False, False, {}, attrs)


def frame(name, units, long_name, dims=(), sizes=None, coords=None, **attrs) -> Variable:
    """A per-frame sampled value (see :class:`Variable`)."""
    return Variable(name, units, long_name, tuple(dims), "f8", "frame", False, False, dict(sizes or {}), attrs,
                    dict(coords or {}))


def series(name, units, long_name, series, dims=(), sizes=None, coords=None, **attrs) -> Variable:
    """A time series sampled on a component's own clock, dims ``(series, *dims)`` (see :class:`Variable`)."""
    return Variable(name, units, long_name, tuple(dims), "f8", "series", False, False, dict(sizes or {}), attrs,
                    dict(coords or {}), series)
