"""MPS operator loops (template; specialised per kernel by :mod:`.generate`).

Loops that take ``end`` visit index[start[i]:end[i]]: pass ``nl.short_end`` for the
short radius (neighbours within re + skin come first in each row) or
``nl.start[1:]`` for the whole row.

Notation (shared/reference/mps-formulas.md section 2): r_ij = r_j - r_i,
r = |r_ij|, w = weight(r, re), d the dimension, n0 and lambda the lattice
constants. Every loop runs over ``targets`` (indices of the particles that need
the result) and over the CSR neighbour list (``start``, ``index``), skipping
pairs with r >= re. ``period[k] > 0`` applies the minimum image along axis k.

Do not import this module directly: the line marked KERNEL-IMPORT is replaced
by the chosen kernel's import when the module is generated.
"""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT

#: LLVM fast-math flags of the parallel neighbour loops (the per-step hot loops). They
#: let LLVM reassociate the neighbour sums and replace divisions by loop-invariant
#: values with multiplications, which is what vectorises those loops (AVX2 gathers,
#: 2-3x faster); results change at round-off level (about 1e-15 relative per pass).
#: No ``nnan``/``ninf``: NaN and Inf propagate as in IEEE arithmetic, so the failure
#: checks still see them. ``MPSFRAME_FASTMATH=0`` generates the module with strict
#: IEEE loops instead (see :mod:`.generate`). Serial loops (matrix assembly, tests'
#: reference operators) are always strict.
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS

FLUID = 0
WALL = 1
GHOST = 2
STORAGE = 3


@njit(cache=True, inline="always")
def _sep(pos, i, j, period, dx):
    """Fill dx = r_j - r_i (minimum image) and return |dx|**2."""
    r2 = 0.0
    for k in range(pos.shape[1]):
        t = pos[j, k] - pos[i, k]
        if period[k] > 0.0:
            t -= period[k] * np.rint(t / period[k])
        dx[k] = t
        r2 += t * t
    return r2


@njit(cache=True, inline="always")
def _sep3(pos, i, j, period):
    """(x, y, z, r**2) of r_ij = r_j - r_i (minimum image; z = 0 in 2D), as scalars so
    that parallel loops need no shared scratch array."""
    x = pos[j, 0] - pos[i, 0]
    if period[0] > 0.0:
        x -= period[0] * np.rint(x / period[0])
    y = pos[j, 1] - pos[i, 1]
    if period[1] > 0.0:
        y -= period[1] * np.rint(y / period[1])
    z = 0.0
    if pos.shape[1] == 3:
        z = pos[j, 2] - pos[i, 2]
        if period[2] > 0.0:
            z -= period[2] * np.rint(z / period[2])
    return x, y, z, x * x + y * y + z * z


@njit(cache=True, inline="always")
def _p_hat(pos, i, first, last, index, p, re2, period):
    """p_hat_i = min(p_i, p_j for index[first:last] within re) (Koshizuka et al. 1998).

    A scalar sweep: the separation is needed only for the few j with p_j below the
    running minimum (a min-reduction would keep a summing loop from vectorising)."""
    ph = p[i]
    for m in range(first, last):
        j = index[m]
        if p[j] < ph:
            x, y, z, r2 = _sep3(pos, i, j, period)
            if r2 < re2:
                ph = p[j]
    return ph


@njit(cache=True, inline="always")
def _approach(vel, j, u0, u1, u2, x, y, z, d):
    """u_ij . r_ij of the pair (i, j), with u_i = (u0, u1, u2): negative when approaching."""
    dot = (vel[j, 0] - u0) * x + (vel[j, 1] - u1) * y
    if d == 3:
        dot += (vel[j, 2] - u2) * z
    return dot


@njit(cache=True, inline="always")
def _artificial_pair(k, dot, r, r2, re, eps):
    """-(d/n0) Pi_ij w / r**2 of the artificial viscosity for an approaching pair, with
    k = (d/n0) alpha c0 l0 and Pi_ij = -alpha c0 l0 dot / (r**2 + eps) (Monaghan 1992)."""
    return k * dot / (r2 + eps) * weight(r, re) / r2


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def number_density(pos, start, end, index, targets, re, period, out):
    """n_i = sum_{j != i} w(r_ij, re)  (Koshizuka & Oka 1996)."""
    re2 = re * re
    for t in prange(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for m in range(start[i], end[i]):
            x, y, z, r2 = _sep3(pos, i, index[m], period)
            if r2 < re2:
                s += weight(np.sqrt(r2), re)
        out[i] = s


@njit(cache=True)
def gradient(pos, start, index, targets, phi, re, n0, period, out):
    """<grad phi>_i = (d/n0) sum_j (phi_j - phi_i) r_ij w / r**2."""
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    c = d / n0
    for t in range(targets.shape[0]):
        i = targets[t]
        for k in range(d):
            out[i, k] = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = _sep(pos, i, j, period, dx)
            if r2 < re2:
                f = c * (phi[j] - phi[i]) * weight(np.sqrt(r2), re) / r2
                for k in range(d):
                    out[i, k] += f * dx[k]


@njit(cache=True)
def divergence(pos, start, index, targets, u, re, n0, period, out):
    """<div u>_i = (d/n0) sum_j (u_j - u_i).r_ij w / r**2."""
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    c = d / n0
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = _sep(pos, i, j, period, dx)
            if r2 < re2:
                dot = 0.0
                for k in range(d):
                    dot += (u[j, k] - u[i, k]) * dx[k]
                s += dot * weight(np.sqrt(r2), re) / r2
        out[i] = c * s


@njit(cache=True)
def laplacian(pos, start, index, targets, phi, re, n0, lam, period, out):
    """<lap phi>_i = (2d/(lambda n0)) sum_j (phi_j - phi_i) w(r, re_lap)."""
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    c = 2.0 * d / (lam * n0)
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = _sep(pos, i, j, period, dx)
            if r2 < re2:
                s += (phi[j] - phi[i]) * weight(np.sqrt(r2), re)
        out[i] = c * s


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def viscous_acceleration(pos, vel, kind, start, index, targets, nu, walls_no_slip, re, n0, lam, period, acc):
    """Add nu <lap u>_i to ``acc`` (Newtonian viscosity, seed eq. 3.19 form).

    Wall and ghost particles carry the wall velocity (zero for fixed walls): with
    ``walls_no_slip`` they enter the sum (no-slip); without, wall pairs are skipped,
    which leaves the tangential stress at the wall zero (free slip).
    """
    d = pos.shape[1]
    re2 = re * re
    c = nu * 2.0 * d / (lam * n0)
    for t in prange(targets.shape[0]):
        i = targets[t]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        u0 = vel[i, 0]
        u1 = vel[i, 1]
        u2 = vel[i, 2] if d == 3 else 0.0
        # two copies of the loop, so that the no-slip one reads no ``kind`` (a byte
        # gather would keep it from vectorising); pairs beyond re add an exact 0
        if walls_no_slip:
            for m in range(start[i], start[i + 1]):
                j = index[m]
                x, y, z, r2 = _sep3(pos, i, j, period)
                f = c * weight(np.sqrt(r2), re)
                f = f if r2 < re2 else 0.0
                a0 += f * (vel[j, 0] - u0)
                a1 += f * (vel[j, 1] - u1)
                if d == 3:
                    a2 += f * (vel[j, 2] - u2)
        else:
            for m in range(start[i], start[i + 1]):
                j = index[m]
                x, y, z, r2 = _sep3(pos, i, j, period)
                f = c * weight(np.sqrt(r2), re)
                f = f if (r2 < re2 and kind[j] == FLUID) else 0.0
                a0 += f * (vel[j, 0] - u0)
                a1 += f * (vel[j, 1] - u1)
                if d == 3:
                    a2 += f * (vel[j, 2] - u2)
        acc[i, 0] += a0
        acc[i, 1] += a1
        if d == 3:
            acc[i, 2] += a2


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def viscous_artificial_acceleration(pos, vel, vel_visc, kind, start, short_end, index, targets, nu, walls_no_slip,
                                    re_lap, n0_lap, lam, alpha, c0, l0, re, n0, period, acc):
    """``viscous_acceleration`` (velocities ``vel_visc``, whole rows, radius ``re_lap``)
    followed by ``artificial_viscosity`` (velocities ``vel``, radius ``re``) in one pass.

    Both read the same neighbours at the same positions: the fused loop computes each
    pair's separation and r once. The two sums are kept apart and added to ``acc`` in
    the order of the separate calls (viscous first): with strict IEEE loops
    (``MPSFRAME_FASTMATH=0``) the result is bit-identical to ``viscous_acceleration``
    then ``artificial_viscosity``, with the default fast-math loops equal to round-off.
    The artificial term only needs r < re, i.e. the short part of each row (``short_end``).
    """
    d = pos.shape[1]
    rl2 = re_lap * re_lap
    cv = nu * 2.0 * d / (lam * n0_lap)
    re2 = re * re
    c = d / n0
    eps = 0.01 * l0 * l0
    k = c * alpha * c0 * l0
    for t in prange(targets.shape[0]):
        i = targets[t]
        v0 = 0.0
        v1 = 0.0
        v2 = 0.0
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        u0 = vel[i, 0]
        u1 = vel[i, 1]
        u2 = vel[i, 2] if d == 3 else 0.0
        w0 = vel_visc[i, 0]
        w1 = vel_visc[i, 1]
        w2 = vel_visc[i, 2] if d == 3 else 0.0
        if walls_no_slip:
            for m in range(start[i], short_end[i]):
                j = index[m]
                x, y, z, r2 = _sep3(pos, i, j, period)
                r = np.sqrt(r2)
                f = cv * weight(r, re_lap)
                f = f if r2 < rl2 else 0.0
                v0 += f * (vel_visc[j, 0] - w0)
                v1 += f * (vel_visc[j, 1] - w1)
                if d == 3:
                    v2 += f * (vel_visc[j, 2] - w2)
                dot = _approach(vel, j, u0, u1, u2, x, y, z, d)
                # branch-free: a receding or distant pair adds an exact 0
                f = _artificial_pair(k, dot, r, r2, re, eps)
                f = f if (r2 < re2 and dot < 0.0) else 0.0
                a0 += f * x
                a1 += f * y
                a2 += f * z
            for m in range(short_end[i], start[i + 1]):
                j = index[m]
                x, y, z, r2 = _sep3(pos, i, j, period)
                f = cv * weight(np.sqrt(r2), re_lap)
                f = f if r2 < rl2 else 0.0
                v0 += f * (vel_visc[j, 0] - w0)
                v1 += f * (vel_visc[j, 1] - w1)
                if d == 3:
                    v2 += f * (vel_visc[j, 2] - w2)
        else:  # free slip: wall and ghost neighbours do not enter the viscous sum
            for m in range(start[i], short_end[i]):
                j = index[m]
                x, y, z, r2 = _sep3(pos, i, j, period)
                r = np.sqrt(r2)
                f = cv * weight(r, re_lap)
                f = f if (r2 < rl2 and kind[j] == FLUID) else 0.0
                v0 += f * (vel_visc[j, 0] - w0)
                v1 += f * (vel_visc[j, 1] - w1)
                if d == 3:
                    v2 += f * (vel_visc[j, 2] - w2)
                dot = _approach(vel, j, u0, u1, u2, x, y, z, d)
                f = _artificial_pair(k, dot, r, r2, re, eps)
                f = f if (r2 < re2 and dot < 0.0) else 0.0
                a0 += f * x
                a1 += f * y
                a2 += f * z
            for m in range(short_end[i], start[i + 1]):
                j = index[m]
                x, y, z, r2 = _sep3(pos, i, j, period)
                f = cv * weight(np.sqrt(r2), re_lap)
                f = f if (r2 < rl2 and kind[j] == FLUID) else 0.0
                v0 += f * (vel_visc[j, 0] - w0)
                v1 += f * (vel_visc[j, 1] - w1)
                if d == 3:
                    v2 += f * (vel_visc[j, 2] - w2)
        acc[i, 0] += v0
        acc[i, 1] += v1
        if d == 3:
            acc[i, 2] += v2
        acc[i, 0] += a0
        acc[i, 1] += a1
        if d == 3:
            acc[i, 2] += a2


@njit(cache=True)
def min_neighbor_pressure(pos, start, index, targets, p, re, period, out):
    """p_hat_i = min(p_i, min_j p_j) over neighbours within re (Koshizuka et al. 1998)."""
    re2 = re * re
    for t in range(targets.shape[0]):
        i = targets[t]
        out[i] = _p_hat(pos, i, start[i], start[i + 1], index, p, re2, period)


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pressure_gradient(pos, start, end, index, targets, p, p_hat, form, re, n0, period, out):
    """<grad p>_i = (d/n0) sum_j P_ij r_ij w / r**2 with the numerator P_ij chosen by ``form``.

    form 0: p_j - p_hat_i (Koshizuka et al. 1998);
    form 1: p_j + p_i (symmetric; Oochi et al. 2010).
    """
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    for t in prange(targets.shape[0]):
        i = targets[t]
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = _sep3(pos, i, j, period)
            if r2 < re2:
                num = p[j] - p_hat[i] if form == 0 else p[j] + p[i]
                f = c * num * weight(np.sqrt(r2), re) / r2
                g0 += f * x
                g1 += f * y
                g2 += f * z
        out[i, 0] = g0
        out[i, 1] = g1
        if d == 3:
            out[i, 2] = g2


@njit(cache=True, fastmath=FASTMATH)
def wall_pressure_extrapolated(pos, kind, start, end, index, walls, p, rho, gvec, re, period, out):
    """p_w = sum_fluid (p_j - rho g.(r_j - r_w)) w / sum_fluid w, clipped at >= 0.

    Kernel-weighted hydrostatic extrapolation of fluid pressure onto the wall
    layer (PolyMPS form, shared/reference/mps-formulas.md section 3). A wall
    particle with no fluid neighbour gets p = 0.
    """
    d = pos.shape[1]
    re2 = re * re
    g0 = gvec[0]
    g1 = gvec[1]
    g2 = gvec[2] if d == 3 else 0.0
    for t in range(walls.shape[0]):  # serial: a few wall particles, not worth a parallel region
        i = walls[t]
        sw = 0.0
        sp = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            if kind[j] != FLUID:
                continue
            x, y, z, r2 = _sep3(pos, i, j, period)
            if r2 < re2:
                w = weight(np.sqrt(r2), re)
                sw += w
                sp += (p[j] - rho * (g0 * x + g1 * y + g2 * z)) * w
        v = sp / sw if sw > 0.0 else 0.0
        out[i] = v if v > 0.0 else 0.0


@njit(cache=True)
def collision(pos, vel, kind, start, index, targets, distance, restitution, dt, period):
    """Pairwise collision of Koshizuka et al.: for r < distance and approaching pairs,
    exchange the impulse J = (1 + e) m/2 (u_i - u_j).e_ij (equal masses; walls are
    infinitely heavy and take the full impulse), then move r_i by dt times the
    velocity change. Acts on ``targets`` (fluid), reading current velocities.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    d2 = distance * distance
    for t in range(targets.shape[0]):
        i = targets[t]
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = _sep(pos, i, j, period, dx)
            if r2 >= d2 or r2 == 0.0:
                continue
            r = np.sqrt(r2)
            approach = 0.0
            for k in range(d):
                approach += (vel[i, k] - vel[j, k]) * dx[k] / r
            if approach <= 0.0:
                continue
            share = 0.5 if kind[j] == FLUID else 1.0
            jimp = (1.0 + restitution) * share * approach
            for k in range(d):
                dv = -jimp * dx[k] / r
                vel[i, k] += dv
                pos[i, k] += dt * dv
                if kind[j] == FLUID:
                    vel[j, k] -= dv
                    pos[j, k] -= dt * dv


@njit(cache=True)
def continuity_number_density(pos, vel, kind, start, index, targets, n_ev, re, re_lap, n0, n0_lap, lam,
                              kappa, c0, gvec, dt, period):
    """Advance the number density by the continuity equation with a diffusive term.

    dn_i/dt = -n_i <div u>_i + kappa (2d/(lambda n0_lap)) sum_{j fluid} (n_j - n_i - nH_ij) w(r, re_lap),
    nH_ij = (n0/c0**2) g.r_ij (the hydrostatic difference, so a fluid at rest is not
    diffused). The diffusive term is the number-density form of the delta-SPH term
    (Molteni & Colagrossi 2009; PolyMPS number-density diffusion, mps-formulas.md
    section 6). ``n_ev`` is updated in place for ``targets``.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    rl2 = re_lap * re_lap
    cdiv = d / n0
    clap = kappa * 2.0 * d / (lam * n0_lap)
    hyd = n0 / (c0 * c0)
    rate = np.empty(targets.shape[0])
    for t in range(targets.shape[0]):
        i = targets[t]
        div = 0.0
        dif = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = _sep(pos, i, j, period, dx)
            if r2 < re2:
                dot = 0.0
                for k in range(d):
                    dot += (vel[j, k] - vel[i, k]) * dx[k]
                div += dot * weight(np.sqrt(r2), re) / r2
            if kappa > 0.0 and kind[j] == FLUID and r2 < rl2:
                gr = 0.0
                for k in range(d):
                    gr += gvec[k] * dx[k]
                dif += (n_ev[j] - n_ev[i] - hyd * gr) * weight(np.sqrt(r2), re_lap)
        rate[t] = -n_ev[i] * cdiv * div + clap * dif
    for t in range(targets.shape[0]):
        n_ev[targets[t]] += dt * rate[t]


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def artificial_viscosity(pos, vel, kind, start, end, index, targets, alpha, c0, l0, re, n0, period, acc):
    """Add the MPS form of Monaghan's artificial viscosity to ``acc``.

    a_i = -(d/n0) sum_j Pi_ij r_ij w / r**2, Pi_ij = -alpha c0 l0 (u_ij.r_ij)/(r**2 + 0.01 l0**2)
    for approaching pairs (u_ij.r_ij < 0), else 0 (Monaghan 1992, with the MPS gradient
    in place of the SPH kernel gradient). Pi_ij is a pressure per density [m2 s-2]:
    it damps the relative normal motion of close pairs (acoustic noise).
    """
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    eps = 0.01 * l0 * l0
    k = c * alpha * c0 * l0
    for t in prange(targets.shape[0]):
        i = targets[t]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        u0 = vel[i, 0]
        u1 = vel[i, 1]
        u2 = vel[i, 2] if d == 3 else 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = _sep3(pos, i, j, period)
            if r2 >= re2:
                continue
            dot = _approach(vel, j, u0, u1, u2, x, y, z, d)
            if dot >= 0.0:
                continue
            f = _artificial_pair(k, dot, np.sqrt(r2), r2, re, eps)
            a0 += f * x
            a1 += f * y
            a2 += f * z
        acc[i, 0] += a0
        acc[i, 1] += a1
        if d == 3:
            acc[i, 2] += a2


@njit(cache=True)
def ppe_matrix(pos, kind, start, index, rows, row_of, re, coef, period):
    """CSR matrix of the projection-MPS pressure Poisson equation (without the
    compressibility term and the floating-cluster correction, see pressure/ppe.py).

    For unknown i = rows[t] (row t) and every fluid or wall-layer neighbour j with
    r_ij < re (ghosts are not part of the system, Koshizuka et al. 1998):

        A_tt = coef sum_j w(r_ij, re)          (Dirichlet neighbours included)
        A_tu = -coef w(r_ij, re)               for j = rows[u] an unknown

    i.e. A p = -(1/rho) <lap p> with coef = 2d/(lambda n0 rho) [m kg-1]
    (Koshizuka & Oka 1996; mps-formulas.md section 4 item 5). Dirichlet
    neighbours (fluid/wall with row_of[j] = -1) have p = 0 and add nothing to
    the right-hand side. ``row_of`` maps particle -> row (-1 for not an unknown).

    Returns (indptr int64, indices int32, data, diag, touches): the diagonal is
    the first entry of each row and is also returned in ``diag``; ``touches[t]``
    says whether row t has a Dirichlet neighbour with w > 0.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    m = rows.shape[0]
    indptr = np.empty(m + 1, np.int64)
    indptr[0] = 0
    for t in range(m):
        i = rows[t]
        c = 1
        for q in range(start[i], start[i + 1]):
            j = index[q]
            if row_of[j] >= 0 and _sep(pos, i, j, period, dx) < re2:
                c += 1
        indptr[t + 1] = indptr[t] + c
    nnz = indptr[m]
    indices = np.empty(nnz, np.int32)
    data = np.empty(nnz)
    diag = np.empty(m)
    touches = np.zeros(m, np.bool_)
    for t in range(m):
        i = rows[t]
        p = indptr[t]
        indices[p] = t
        p += 1
        s = 0.0
        for q in range(start[i], start[i + 1]):
            j = index[q]
            kj = kind[j]
            if kj != FLUID and kj != WALL:
                continue
            r2 = _sep(pos, i, j, period, dx)
            if r2 >= re2:
                continue
            w = weight(np.sqrt(r2), re)
            s += w
            u = row_of[j]
            if u >= 0:
                indices[p] = u
                data[p] = -coef * w
                p += 1
            elif w > 0.0:
                touches[t] = True
        diag[t] = coef * s
        data[indptr[t]] = coef * s
    return indptr, indices, data, diag, touches


# --------------------------------------------------------------------------- rheology
# Loops of the non-Newtonian viscosity models (mpsframe.viscosity.rheology).


@njit(cache=True, inline="always")
def _pair_viscosity(mu_i, mu_j, mean):
    """mu_ij for ``mean`` 0: harmonic 2 mu_i mu_j/(mu_i + mu_j); 1: arithmetic
    (mu_i + mu_j)/2; 2: geometric sqrt(mu_i mu_j)."""
    if mean == 0:
        s = mu_i + mu_j
        return 2.0 * mu_i * mu_j / s if s > 0.0 else 0.0
    if mean == 1:
        return 0.5 * (mu_i + mu_j)
    return np.sqrt(mu_i * mu_j)


@njit(cache=True)
def shear_rate(pos, vel, kind, start, index, targets, walls_no_slip, corrected, re, n0, period, out):
    """Shear rate gamma_dot_i = sqrt(2 E:E) from the MPS velocity gradient.

    G_ab = (d/n0) sum_j (u_a,j - u_a,i)(x_b,j - x_b,i) w(r_ij, re) / r**2  (MPS
    gradient, seed eq. 2.9), E = (G + G^T)/2, gamma_dot = sqrt(2 E_ab E_ab)
    = sqrt(Delta_ij Delta_ij / 2) with Delta = 2E, the seed's eq. 4.6; in 2D
    gamma_dot = sqrt(2 u_x**2 + 2 v_y**2 + (u_y + v_x)**2) (mps-formulas.md
    section 5). With ``corrected`` the gradient is multiplied by the inverse of
    M = (d/n0) sum_j w r_ij r_ij^T / r**2 (corrective matrix of Khayyer & Gotoh
    2011, mps-formulas.md section 2), which makes it exact for linear velocity
    fields on any particle arrangement (sheared rows, free surface); where M is
    near-singular (det M < 1e-3 (tr M / d)**d) the plain gradient is kept.
    Wall and ghost particles enter with the velocity in ``vel`` when
    ``walls_no_slip``; otherwise they are skipped. Units s-1.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    g = np.empty((d, d))
    mm = np.empty((d, d))
    inv = np.empty((d, d))
    gc = np.empty((d, d))
    re2 = re * re
    c = d / n0
    for t in range(targets.shape[0]):
        i = targets[t]
        for a in range(d):
            for b in range(d):
                g[a, b] = 0.0
                mm[a, b] = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            if not walls_no_slip and kind[j] != FLUID:
                continue
            r2 = _sep(pos, i, j, period, dx)
            if r2 < re2 and r2 > 0.0:
                f = weight(np.sqrt(r2), re) / r2
                for a in range(d):
                    du = (vel[j, a] - vel[i, a]) * f
                    for b in range(d):
                        g[a, b] += du * dx[b]
                        mm[a, b] += f * dx[a] * dx[b]
        use = False
        if corrected:
            if d == 2:
                det = mm[0, 0] * mm[1, 1] - mm[0, 1] * mm[1, 0]
                tr = 0.5 * (mm[0, 0] + mm[1, 1])
                if tr > 0.0 and det > 1e-3 * tr * tr:
                    inv[0, 0] = mm[1, 1] / det
                    inv[1, 1] = mm[0, 0] / det
                    inv[0, 1] = -mm[0, 1] / det
                    inv[1, 0] = -mm[1, 0] / det
                    use = True
            else:
                c00 = mm[1, 1] * mm[2, 2] - mm[1, 2] * mm[2, 1]
                c01 = mm[1, 2] * mm[2, 0] - mm[1, 0] * mm[2, 2]
                c02 = mm[1, 0] * mm[2, 1] - mm[1, 1] * mm[2, 0]
                det = mm[0, 0] * c00 + mm[0, 1] * c01 + mm[0, 2] * c02
                tr = (mm[0, 0] + mm[1, 1] + mm[2, 2]) / 3.0
                if tr > 0.0 and det > 1e-3 * tr * tr * tr:
                    inv[0, 0] = c00 / det
                    inv[1, 0] = c01 / det
                    inv[2, 0] = c02 / det
                    inv[0, 1] = (mm[0, 2] * mm[2, 1] - mm[0, 1] * mm[2, 2]) / det
                    inv[1, 1] = (mm[0, 0] * mm[2, 2] - mm[0, 2] * mm[2, 0]) / det
                    inv[2, 1] = (mm[0, 1] * mm[2, 0] - mm[0, 0] * mm[2, 1]) / det
                    inv[0, 2] = (mm[0, 1] * mm[1, 2] - mm[0, 2] * mm[1, 1]) / det
                    inv[1, 2] = (mm[0, 2] * mm[1, 0] - mm[0, 0] * mm[1, 2]) / det
                    inv[2, 2] = (mm[0, 0] * mm[1, 1] - mm[0, 1] * mm[1, 0]) / det
                    use = True
        if use:
            # G M^-1 (the d/n0 factors cancel)
            for a in range(d):
                for b in range(d):
                    s = 0.0
                    for k in range(d):
                        s += g[a, k] * inv[k, b]
                    gc[a, b] = s
        else:
            for a in range(d):
                for b in range(d):
                    gc[a, b] = c * g[a, b]
        s = 0.0
        for a in range(d):
            for b in range(d):
                e = 0.5 * (gc[a, b] + gc[b, a])
                s += e * e
        out[i] = np.sqrt(2.0 * s)


@njit(cache=True)
def wall_shepard(pos, values, kind, start, index, fluid, re, period, out, den):
    """Shepard extrapolation of a fluid field onto wall and ghost particles.

    out[j] = sum_f w(r_fj, re) values[f] / den[j],  den[j] = sum_f w(r_fj, re),
    over the fluid particles f (``fluid``) within re of the non-fluid particle j
    (0 where there is none). Scattered from the fluid side of the neighbour list,
    so ghosts (which have no list of their own) are reached too. ``values`` and
    ``out`` are (N, k). Used for the extrapolated no-slip wall velocity
    u_w = 2 v_w - <u>_w of Adami, Hu & Adams (2012, J. Comput. Phys. 231:7057,
    eqs. 22-23) and for the wall particles' effective viscosity.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    nk = values.shape[1]
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            den[i] = 0.0
            for k in range(nk):
                out[i, k] = 0.0
    for t in range(fluid.shape[0]):
        i = fluid[t]
        for m in range(start[i], start[i + 1]):
            j = index[m]
            if kind[j] == FLUID:
                continue
            r2 = _sep(pos, i, j, period, dx)
            if r2 < re2:
                w = weight(np.sqrt(r2), re)
                den[j] += w
                for k in range(nk):
                    out[j, k] += w * values[i, k]
    for j in range(kind.shape[0]):
        if kind[j] != FLUID and den[j] > 0.0:
            for k in range(nk):
                out[j, k] /= den[j]


@njit(cache=True)
def variable_viscous_acceleration(pos, vel, kind, start, index, targets, mu, rho, mean, walls_no_slip,
                                  re, n0, lam, period, acc):
    """Add (1/rho) <div(mu grad u)>_i to ``acc`` (variable-viscosity Laplacian).

    a_i = (2d/(lambda n0 rho)) sum_j mu_ij (u_j - u_i) w(r_ij, re_lap), with mu_ij
    the harmonic (default), arithmetic or geometric mean of mu_i and mu_j for fluid pairs
    (PolyMPS form, mps-formulas.md section 5; seed eq. 4.4) and mu_ij = mu_j for a
    wall or ghost neighbour j, whose mu_j and velocity the caller has set (e.g.
    extrapolated from the fluid, ``wall_shepard``); without ``walls_no_slip`` wall
    pairs are skipped (free slip). A constant mu with wall velocities at the wall's
    own velocity reduces this to the Newtonian ``viscous_acceleration``.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    c = 2.0 * d / (lam * n0 * rho)
    for t in range(targets.shape[0]):
        i = targets[t]
        for m in range(start[i], start[i + 1]):
            j = index[m]
            if kind[j] != FLUID:
                if not walls_no_slip:
                    continue
                mij = mu[j]
            else:
                mij = _pair_viscosity(mu[i], mu[j], mean)
            r2 = _sep(pos, i, j, period, dx)
            if r2 < re2:
                f = c * mij * weight(np.sqrt(r2), re)
                for k in range(d):
                    acc[i, k] += f * (vel[j, k] - vel[i, k])


@njit(cache=True)
def viscous_matrix(pos, wall_vel, kind, start, index, rows, row_of, mu, coef, mean, walls_no_slip, extrapolate,
                   re, period):
    """CSR matrix of the backward-Euler viscous step (I - dt/rho L_mu) u = b.

    For unknown i = rows[t] (row t, a fluid particle) and every neighbour j with
    r_ij < re (the Laplacian radius), mu_ij as in ``variable_viscous_acceleration``
    (mu_j for a wall or ghost j):

        A_tt = 1 + coef sum_j mu_ij w(r_ij, re)
        A_tu = -coef mu_ij w(r_ij, re)           for j = rows[u] an unknown
        b_wall[t] = coef sum_{j wall} mu_j w(r_ij, re) wall_vel[j]

    with coef = dt 2d/(lambda n0 rho) [s m kg-1], so that coef mu_ij w is
    dimensionless. With ``extrapolate`` the wall velocity is the implicit
    extrapolation u_j = wall_vel[j] - sum_f (w_fj/D_j) u_f (D_j = sum_f w_fj over the
    fluid within re; Adami et al. 2012 with wall_vel = 2 v_w), which adds
    coef sum_j (mu_j/D_j) w_tj w_uj to A_tu for every wall j next to both rows.
    A is symmetric (mu_ij = mu_ji, w symmetric) and positive definite (strictly
    diagonally dominant, plus a positive semi-definite W diag W^T part): CG applies.

    Returns (indptr int64, indices int32, data, b_wall (m, d)); the diagonal is the
    first entry of each row.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    m = rows.shape[0]
    n = kind.shape[0]
    cap = 0
    for t in range(m):
        i = rows[t]
        cap += start[i + 1] - start[i]
    # pass 1: fluid-fluid entries, fluid-wall pairs, diagonal, wall right-hand side
    fptr = np.empty(m + 1, np.int64)
    fcol = np.empty(cap, np.int64)
    fval = np.empty(cap)
    wptr = np.empty(m + 1, np.int64)
    wcol = np.empty(cap, np.int64)
    wval = np.empty(cap)
    diag = np.ones(m)
    bwall = np.zeros((m, d))
    wid = np.full(n, -1, np.int64)
    nwall = 0
    pf = 0
    pw = 0
    fptr[0] = 0
    wptr[0] = 0
    for t in range(m):
        i = rows[t]
        for q in range(start[i], start[i + 1]):
            j = index[q]
            u = row_of[j]
            if u < 0 and (kind[j] == FLUID or not walls_no_slip):
                continue
            r2 = _sep(pos, i, j, period, dx)
            if r2 >= re2:
                continue
            w = weight(np.sqrt(r2), re)
            if u >= 0:
                a = coef * _pair_viscosity(mu[i], mu[j], mean) * w
                fcol[pf] = u
                fval[pf] = -a
                pf += 1
            else:
                a = coef * mu[j] * w
                for k in range(d):
                    bwall[t, k] += a * wall_vel[j, k]
                if wid[j] < 0:
                    wid[j] = nwall
                    nwall += 1
                wcol[pw] = wid[j]
                wval[pw] = w
                pw += 1
            diag[t] += a
        fptr[t + 1] = pf
        wptr[t + 1] = pw
    # walls -> (row, w) adjacency, D_j and g_j = coef mu_j / D_j
    cnt = np.zeros(nwall + 1, np.int64)
    for p in range(pw):
        cnt[wcol[p] + 1] += 1
    for c in range(nwall):
        cnt[c + 1] += cnt[c]
    fill = cnt[:-1].copy()
    arow = np.empty(pw, np.int64)
    aw = np.empty(pw)
    dsum = np.zeros(nwall)
    for t in range(m):
        for p in range(wptr[t], wptr[t + 1]):
            c = wcol[p]
            arow[fill[c]] = t
            aw[fill[c]] = wval[p]
            fill[c] += 1
            dsum[c] += wval[p]
    gw = np.zeros(nwall)
    if extrapolate:
        for j in range(n):
            c = wid[j]
            if c >= 0 and dsum[c] > 0.0:
                gw[c] = coef * mu[j] / dsum[c]
    # pass 2: row accumulation (fluid entries + wall products), diagonal first
    acc = np.zeros(m)
    mark = np.full(m, -1, np.int64)
    cols = np.empty(m, np.int64)
    indptr = np.empty(m + 1, np.int64)
    est = pf + m
    if extrapolate:
        for p in range(pw):
            c = wcol[p]
            est += cnt[c + 1] - cnt[c]
    indices = np.empty(est, np.int32)
    data = np.empty(est)
    nnz = 0
    indptr[0] = 0
    for t in range(m):
        nc = 0
        mark[t] = t
        acc[t] = diag[t]
        cols[nc] = t
        nc += 1
        for p in range(fptr[t], fptr[t + 1]):
            u = fcol[p]
            if mark[u] != t:
                mark[u] = t
                acc[u] = 0.0
                cols[nc] = u
                nc += 1
            acc[u] += fval[p]
        if extrapolate:
            for p in range(wptr[t], wptr[t + 1]):
                c = wcol[p]
                f0 = gw[c] * wval[p]
                for q in range(cnt[c], cnt[c + 1]):
                    u = arow[q]
                    if mark[u] != t:
                        mark[u] = t
                        acc[u] = 0.0
                        cols[nc] = u
                        nc += 1
                    acc[u] += f0 * aw[q]
        for k in range(nc):
            indices[nnz] = cols[k]
            data[nnz] = acc[cols[k]]
            nnz += 1
        indptr[t + 1] = nnz
    return indptr, indices[:nnz], data[:nnz], bwall


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def number_density_asymmetry(pos, start, end, index, targets, re, n0, l0, period, n_out, a_out):
    """n_i (as :func:`number_density`) and, in the same neighbour pass, the
    neighbourhood asymmetry a_i = |sum_j r_ij w(r_ij, re)| / (n0 l0) [spacings].

    a_i is zero for a complete (symmetric) neighbourhood and of order 0.3-0.5 at a
    free surface: a second free-surface criterion beside n_i < beta n0, which is
    fooled where dry wall particles fill a surface particle's neighbourhood (after
    the auxiliary criterion of Khayyer, Gotoh & Shao 2009).
    """
    re2 = re * re
    for t in prange(targets.shape[0]):
        i = targets[t]
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        nsum = 0.0
        for m in range(start[i], end[i]):
            x, y, z, r2 = _sep3(pos, i, index[m], period)
            if r2 < re2:
                w = weight(np.sqrt(r2), re)
                nsum += w
                s0 += x * w
                s1 += y * w
                s2 += z * w
        n_out[i] = nsum
        a_out[i] = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2) / (n0 * l0)


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pressure_gradient_difference(pos, start, end, index, targets, p, re, n0, period, out):
    """<grad p>_i with the numerator p_j - p_hat_i and p_hat_i = min(p_i, p_j within re)
    computed in the same call (Koshizuka et al. 1998): two sweeps over i's neighbours
    while they are in cache, instead of a separate p_hat pass over all particles. The
    p_hat sweep (:func:`_p_hat`) is scalar; the sum sweep is branch-free and vectorises."""
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    for t in prange(targets.shape[0]):
        i = targets[t]
        ph = _p_hat(pos, i, start[i], end[i], index, p, re2, period)
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = _sep3(pos, i, j, period)
            f = c * (p[j] - ph) * weight(np.sqrt(r2), re) / r2
            f = f if r2 < re2 else 0.0  # branch-free: a pair beyond re adds an exact 0
            g0 += f * x
            g1 += f * y
            g2 += f * z
        out[i, 0] = g0
        out[i, 1] = g1
        if d == 3:
            out[i, 2] = g2


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pressure_gradient_corrected(pos, start, end, index, targets, p, re, n0, min_det, period, out):
    """Difference-form pressure gradient with the corrective matrix of Khayyer & Gotoh (2011):

    <grad p>_i = A_i^-1 sum_j (p_j - p_hat_i) w r_ij / r**2,  A_i = sum_j w r_ij (x) r_ij / r**2,

    p_hat_i = min(p_i, p_j within re) as in :func:`pressure_gradient_difference`. On a
    complete lattice neighbourhood A_i = (n0/d) I and the result is the standard MPS
    gradient; in a truncated one (free surface) the gradient of a linear field stays
    exact. Where det(A_i) < ``min_det`` (n0/d)**d (a few scattered neighbours) the
    standard (d/n0) normalisation is used instead.
    """
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    aref = (n0 / d) ** d
    for t in prange(targets.shape[0]):
        i = targets[t]
        ph = _p_hat(pos, i, start[i], end[i], index, p, re2, period)
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        axx = 0.0
        axy = 0.0
        axz = 0.0
        ayy = 0.0
        ayz = 0.0
        azz = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = _sep3(pos, i, j, period)
            wr = weight(np.sqrt(r2), re) / r2
            wr = wr if r2 < re2 else 0.0  # branch-free: a pair beyond re adds an exact 0
            f = (p[j] - ph) * wr
            g0 += f * x
            g1 += f * y
            g2 += f * z
            axx += wr * x * x
            axy += wr * x * y
            axz += wr * x * z
            ayy += wr * y * y
            ayz += wr * y * z
            azz += wr * z * z
        if d == 2:
            det = axx * ayy - axy * axy
            if det > min_det * aref:
                out[i, 0] = (ayy * g0 - axy * g1) / det
                out[i, 1] = (axx * g1 - axy * g0) / det
            else:
                out[i, 0] = c * g0
                out[i, 1] = c * g1
        else:
            c00 = ayy * azz - ayz * ayz
            c01 = axz * ayz - axy * azz
            c02 = axy * ayz - axz * ayy
            c11 = axx * azz - axz * axz
            c12 = axy * axz - axx * ayz
            c22 = axx * ayy - axy * axy
            det = axx * c00 + axy * c01 + axz * c02
            if det > min_det * aref:
                out[i, 0] = (c00 * g0 + c01 * g1 + c02 * g2) / det
                out[i, 1] = (c01 * g0 + c11 * g1 + c12 * g2) / det
                out[i, 2] = (c02 * g0 + c12 * g1 + c22 * g2) / det
            else:
                out[i, 0] = c * g0
                out[i, 1] = c * g1
                out[i, 2] = c * g2


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def particle_shift(pos, kind, n, start, end, index, targets, re, n0, diffusivity, surface, max_shift, period, out):
    """Fickian particle shift dr_i = -D <grad C>_i, written to ``out`` (not applied).

    C_i = n_i/n0 (C_j = 1 for wall and ghost particles) and
    <grad C>_i = (d/n0) sum_j (C_i + C_j) r_ij w / r**2, so particles move down the
    concentration gradient, away from crowded neighbourhoods (Lind et al. 2012, in the
    MPS form of Jandaghian & Shakibaeinia 2020); D = ``diffusivity`` [m2]. Where
    n_i < ``surface`` (a free-surface neighbourhood) only the part tangential to the
    surface is kept, the normal being -sum_j r_ij w / r normalised (Lind et al. 2012),
    so that the surface is not pulled outwards. |dr_i| is capped at ``max_shift`` [m].
    """
    re2 = re * re
    d = pos.shape[1]
    c = d / n0
    for t in prange(targets.shape[0]):
        i = targets[t]
        ci = n[i] / n0
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = _sep3(pos, i, j, period)
            if r2 < re2 and r2 > 0.0:
                r = np.sqrt(r2)
                w = weight(r, re)
                cj = n[j] / n0 if kind[j] == FLUID else 1.0
                f = (ci + cj) * w / r2
                g0 += f * x
                g1 += f * y
                g2 += f * z
                f = w / r
                s0 += f * x
                s1 += f * y
                s2 += f * z
        k = -diffusivity * c
        d0 = k * g0
        d1 = k * g1
        d2 = k * g2
        if n[i] < surface:
            sn = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
            if sn > 0.0:
                dot = -(d0 * s0 + d1 * s1 + d2 * s2) / sn
                d0 += dot * s0 / sn
                d1 += dot * s1 / sn
                d2 += dot * s2 / sn
        a = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if a > max_shift:
            f = max_shift / a
            d0 *= f
            d1 *= f
            d2 *= f
        out[i, 0] = d0
        out[i, 1] = d1
        if d == 3:
            out[i, 2] = d2
