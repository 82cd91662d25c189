"""The storage pool: fixed inactive particle slots for open boundaries (seed section 3.4.3.1).

Shakibaeinia & Jin (2010)'s particle recycling, as the seed thesis describes it:
a fixed number of particle slots is allocated before the run; a fluid particle
that leaves through an outflow (or back through an inflow) becomes a storage
slot with its properties reset to zero (directly, or after serving as an outflow
ghost: :meth:`StoragePool.retire` then :meth:`StoragePool.release`), and an
inflow turns storage slots into fluid particles. Nothing is reallocated during
a run, so

    active + storage = capacity                          (every step)
    entered - left   = fluid(t) - fluid(0)               (every step)

hold exactly. When an inflow needs more slots than are free, the run stops with
:class:`StorageExhausted` (a :class:`~mpsframe.errors.NumericalFailure`, CLI
exit 3) that says how many slots were needed and how to size the pool: inflow is
never dropped silently.

The pool is shared by all open-boundary handlers of a run and created by the
first of them to ask (:func:`get_pool`). Scenes that declare open boundaries
append the storage slots to the state; :func:`storage_size` sizes them.
"""

from __future__ import annotations

import math

import numpy as np

from mpsframe.errors import NumericalFailure
from mpsframe.state import FLUID, GHOST, STORAGE


class StorageExhausted(NumericalFailure):
    """The storage pool ran dry: an inflow needed more slots than were free."""


def storage_size(rate: float, duration: float, margin: float = 1.5, floor: int = 0) -> int:
    """Number of storage slots for an inflow of ``rate`` particles per second.

    N = ceil(margin * rate * duration) + floor.

    Parameters
    ----------
    rate : particles entering per second [s-1] (e.g. sum_j u(y_j) / dl for a
        known-velocity inflow, seed eq. 3.21)
    duration : seconds of inflow to cover before outflow returns slots [s]
        (the run length, or a shorter horizon such as two flow-through times)
    margin : safety factor (>= 1)
    floor : slots always added (e.g. a few rows, so a run of length 0 still has some)
    """
    return int(math.ceil(max(margin, 1.0) * max(rate, 0.0) * max(duration, 0.0))) + int(floor)


class StoragePool:
    """Free storage slots of one run, as a stack of particle indices.

    Attributes
    ----------
    capacity : int, particle slots of the state (all kinds)
    entered, left : int, particles turned storage -> fluid and fluid -> storage
        since the start
    entered_by, left_by : dict, the same per handler name
    fluid0 : int, fluid particles at the start
    peak_used : int, the largest ``entered - left`` seen (slots the run needed
        beyond the initial fluid)
    """

    def __init__(self, sim):
        st = sim.state
        self.sim = sim
        self.capacity = st.capacity
        free = np.nonzero(st.kind == STORAGE)[0]
        self.initial_free = int(free.size)
        # the stack; a slot can only be here once; the unused tail holds -1 (it is saved for restarts)
        self._free = np.full(st.capacity, -1, np.int64)
        self._free[: free.size] = free[::-1]  # lowest index on top
        self.n_free = int(free.size)
        self.entered = 0
        self.left = 0
        self.entered_by: dict = {}
        self.left_by: dict = {}
        self.fluid0 = int(np.count_nonzero(st.kind == FLUID))
        self.peak_used = 0
        self.dirty = False
        self.sizing_hint = ""

    # ---------------------------------------------------------------- slots
    def take(self, count: int, who: str) -> np.ndarray:
        """Turn ``count`` storage slots into fluid particles; return their indices.

        The caller sets their position, velocity and pressure. Raises
        :class:`StorageExhausted` when fewer than ``count`` slots are free.
        """
        if count <= 0:
            return np.empty(0, np.int64)
        if count > self.n_free:
            sim = self.sim
            need = self.entered - self.left + count - self.initial_free
            raise StorageExhausted(
                f"storage pool ran dry: {who} needed {count} slot(s), {self.n_free} free of {self.initial_free} "
                f"(entered {self.entered}, left {self.left}; the run needs at least {self.initial_free + need} slots); "
                f"size the pool larger{self.sizing_hint}", sim.time, sim.steps)
        top = self.n_free
        idx = self._free[top - count: top][::-1].copy()
        self.n_free -= count
        self.sim.state.kind[idx] = FLUID
        self.entered += count
        self.entered_by[who] = self.entered_by.get(who, 0) + count
        self.peak_used = max(self.peak_used, self.entered - self.left)
        self.dirty = True
        return idx

    def give(self, idx, who: str) -> None:
        """Return fluid particles ``idx`` to the pool: kind STORAGE, properties zeroed."""
        idx = np.asarray(idx, np.int64)
        if idx.size == 0:
            return
        st = self.sim.state
        if np.any(st.kind[idx] != FLUID):  # pragma: no cover - guards handler bugs
            raise RuntimeError(f"{who} returned particles that are not fluid")
        self._to_storage(idx)
        self.left += int(idx.size)
        self.left_by[who] = self.left_by.get(who, 0) + int(idx.size)

    def retire(self, idx, who: str) -> None:
        """Fluid particles ``idx`` leave the fluid but stay active as ghosts (an
        outflow's ghost layer); counted as left. :meth:`release` frees them later."""
        idx = np.asarray(idx, np.int64)
        if idx.size == 0:
            return
        st = self.sim.state
        if np.any(st.kind[idx] != FLUID):  # pragma: no cover - guards handler bugs
            raise RuntimeError(f"{who} retired particles that are not fluid")
        st.kind[idx] = GHOST
        st.ghost_parent[idx] = idx  # own parent: the handler sets the pressure
        self.left += int(idx.size)
        self.left_by[who] = self.left_by.get(who, 0) + int(idx.size)
        self.dirty = True

    def release(self, idx) -> None:
        """Return ghosts ``idx`` (retired fluid, or an open boundary's initial ghosts)
        to the pool: kind STORAGE, properties zeroed. Not counted as left (they were
        counted when they left the fluid)."""
        idx = np.asarray(idx, np.int64)
        if idx.size == 0:
            return
        st = self.sim.state
        if np.any(st.kind[idx] != GHOST):  # pragma: no cover - guards handler bugs
            raise RuntimeError("released particles that are not ghosts")
        self._to_storage(idx)

    def _to_storage(self, idx) -> None:
        st = self.sim.state
        st.kind[idx] = STORAGE
        st.position[idx] = 0.0
        st.velocity[idx] = 0.0
        st.pressure[idx] = 0.0
        st.number_density[idx] = 0.0
        for arr in st.extra.values():
            arr[idx] = 0
        self._free[self.n_free: self.n_free + idx.size] = idx
        self.n_free += idx.size
        self.dirty = True

    def init_entered(self, idx) -> None:
        """Tell the run's components that particles ``idx`` entered the fluid (their
        position, velocity and pressure set), so that each fills its own per-particle
        state for them (e.g. the continuity number density of the EOS solver)."""
        self.sim.couplings.particles_activated(self.sim, idx)

    def commit(self) -> None:
        """Recompute the simulation's index arrays if kinds changed since the last commit."""
        if self.dirty:
            self.sim.refresh_indices()
            self.dirty = False

    # ---------------------------------------------------------------- restart
    def restart_state(self) -> dict:
        """The free-slot stack and the counters (fixed shapes), for a restart."""
        return {"pool_free": self._free.copy(), "pool_n_free": np.array(self.n_free),
                "pool_entered": np.array(self.entered), "pool_left": np.array(self.left),
                "pool_peak": np.array(self.peak_used), "pool_fluid0": np.array(self.fluid0),
                "pool_initial_free": np.array(self.initial_free)}

    def load_restart_state(self, values) -> None:
        self._free[:] = values["pool_free"]
        self.n_free = int(values["pool_n_free"])
        self.entered = int(values["pool_entered"])
        self.left = int(values["pool_left"])
        self.peak_used = int(values["pool_peak"])
        self.fluid0 = int(values["pool_fluid0"])
        self.initial_free = int(values["pool_initial_free"])
        self.dirty = True
        self.commit()

    # ---------------------------------------------------------------- accounting
    def counts(self) -> dict:
        """Mass accounting of the current state (particle counts)."""
        kind = self.sim.state.kind
        storage = int(np.count_nonzero(kind == STORAGE))
        return {
            "fluid": int(np.count_nonzero(kind == FLUID)),
            "storage": storage,
            "active": int(self.capacity - storage),
            "entered": self.entered,
            "left": self.left,
        }

    def check_invariants(self) -> None:
        """Raise AssertionError unless active + storage = capacity, the stack agrees
        with the kinds, and entered - left = fluid - fluid0."""
        c = self.counts()
        assert c["active"] + c["storage"] == self.capacity
        assert c["storage"] == self.n_free, (c["storage"], self.n_free)
        assert c["entered"] - c["left"] == c["fluid"] - self.fluid0, c


VARIABLES = {
    "fluid_particles": "fluid particles (active fluid)",
    "storage_particles": "free storage slots",
    "active_particles": "active particles (fluid, wall, ghost): capacity - storage",
    "entered_particles": "particles entered since t = 0 (storage -> fluid), cumulative",
    "left_particles": "particles left since t = 0 (fluid -> storage), cumulative",
}


def get_pool(sim) -> tuple[StoragePool, bool]:
    """The run's storage pool, shared by its open boundaries through ``sim.couplings``.

    Returns the pool and whether this call created it (its creator reports the
    mass accounting and saves the pool's restart state).
    """
    return sim.couplings.shared("storage_pool", lambda: StoragePool(sim))


def pool_of(sim) -> StoragePool:
    """The storage pool of a run with open boundaries."""
    return get_pool(sim)[0]


def pool_variables() -> dict:
    """Output declarations of the mass-accounting variables (per frame, counts)."""
    return {name: ((), {}, {"units": "1", "long_name": text}) for name, text in VARIABLES.items()}


def pool_sample(pool: StoragePool) -> dict:
    c = pool.counts()
    return {"fluid_particles": c["fluid"], "storage_particles": c["storage"], "active_particles": c["active"],
            "entered_particles": c["entered"], "left_particles": c["left"]}
