"""The sampling clock and buffer of a time series that a component records on its own interval.

A component that declares series variables (``series_variables``, see
:class:`mpsframe.components.Component`) samples them in a stage function and
hands the samples to the writer at every output frame (``drain_series``). A
:class:`SeriesRecorder` does the bookkeeping for one series:

- the clock: with ``every = 0`` a sample is due at the end of every step; with
  ``every > 0`` the sample times are ``k * every`` (k = 0, 1, 2, ...) and a
  sample is taken at the end of the first step whose time reaches the next one
  (to within ``1e-9 every``, so that a step shortened to land on an output time
  that is also a sample time takes it); a step longer than ``every`` takes one
  sample and the clock moves on to the first sample time after it. The time
  stored with a sample is the simulated time of the state it was taken from;
- the first sample, of the initial state at t = 0, is taken when the first
  frame is drained (the run writes frame 0 before its first step);
- the buffer of samples since the last drain;
- the restart state: the index k of the next sample time and whether the first
  sample was taken. The writer drains every series before it saves the
  components' restart states, so the buffer is empty at every frame and a
  restart continues the clock where the uninterrupted run had it.
"""

from __future__ import annotations

import math

import numpy as np

#: a sample is due when t >= k * every - TOLERANCE * every
TOLERANCE = 1e-9


class SeriesRecorder:
    """Clock and buffer of one series (module docstring).

    Parameters
    ----------
    every : float
        Sampling interval [s]; 0 samples at the end of every step.
    """

    def __init__(self, every: float):
        if not every >= 0.0:
            raise ValueError(f"sampling interval {every!r}: must be >= 0")
        self.every = float(every)
        #: index k of the next sample time k * every (every > 0)
        self.next_index = 0
        #: whether the first sample (of the initial state) was taken
        self.started = False
        #: buffered (time, {name: value}) pairs; one list, so that a drain from a signal handler sees whole samples
        self._samples: list[tuple] = []

    def due(self, t: float) -> bool:
        """Whether a sample is due for the state at simulated time ``t`` [s] (the end of a step)."""
        if not self.started:
            return False  # the first sample is the initial state's, taken at the first drain
        if self.every == 0.0:
            return True
        return t >= self.next_index * self.every - TOLERANCE * self.every

    def record(self, t: float, values: dict) -> None:
        """Buffer the sample ``{name: value}`` of the state at time ``t`` and move the clock on."""
        self._samples.append((float(t), {k: np.array(v, dtype=float, copy=True) for k, v in values.items()}))
        self.started = True
        if self.every > 0.0:
            reached = int(math.floor(t / self.every + TOLERANCE)) + 1
            self.next_index = max(self.next_index + 1, reached)

    def drain(self, t: float, sample) -> tuple[np.ndarray, dict]:
        """The buffered samples as ``(times, {name: values})``, the buffer emptied.

        ``sample()`` returns the sample of the current state; it is called only for
        the first sample of a run (the initial state at time ``t``).
        """
        if not self.started:
            self.record(t, sample())
        samples, self._samples = self._samples, []
        times = np.array([t for t, _ in samples], float)
        names = samples[0][1].keys() if samples else ()
        values = {k: np.stack([row[k] for _, row in samples]) for k in names}
        return times, values

    def restart_state(self) -> dict:
        """The clock, as ``{key: number}`` (the buffer is empty at every frame)."""
        return {"next_index": np.int64(self.next_index), "started": np.int8(self.started)}

    def load_restart_state(self, values: dict) -> None:
        """Restore :meth:`restart_state`."""
        self.next_index = int(values["next_index"])
        self.started = bool(int(values["started"]))
        self._samples = []


__all__ = ["SeriesRecorder", "TOLERANCE"]
