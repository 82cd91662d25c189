"""The CG solver of the pressure Poisson equation chosen by the configuration.

``pressure.preconditioner`` and ``pressure.cg_backend`` pick one implementation of
the :class:`mpsframe.pressure.cg.CGSolver` interface; a new backend is added here.
"""

from __future__ import annotations

from mpsframe.pressure.amg_reuse import AMGReuseCG
from mpsframe.pressure.cg import AMGRebuildCG, CGSolver, NumbaCG, ScipyCG
from mpsframe.pressure.incomplete_cholesky import IncompleteCholeskyCG, ReusedIncompleteCholeskyCG


def make_solver(preconditioner: str, backend: str, tolerance: float, maxiter: int,
                rebuild_ratio: float = 1.5, ic_omega: float = 0.97, ic_rebuild_ratio: float = 1.5) -> CGSolver:
    """The solver of ``preconditioner`` (jacobi, none, ic, ic_reuse, amg, amg_reuse) and ``backend``
    (scipy, numba; numba takes jacobi or none; ic and ic_reuse are numba's own), as validated by the
    PPE's config."""
    if preconditioner in ("jacobi", "none"):
        cls = NumbaCG if backend == "numba" else ScipyCG
        return cls(tolerance, maxiter, jacobi=preconditioner == "jacobi")
    if preconditioner == "ic":
        return IncompleteCholeskyCG(tolerance, maxiter, ic_omega)
    if preconditioner == "ic_reuse":
        return ReusedIncompleteCholeskyCG(tolerance, maxiter, ic_omega, ic_rebuild_ratio)
    if preconditioner == "amg":
        return AMGRebuildCG(tolerance, maxiter)
    if preconditioner == "amg_reuse":
        return AMGReuseCG(tolerance, maxiter, rebuild_ratio)
    raise ValueError(f"unknown PPE preconditioner {preconditioner!r}")
