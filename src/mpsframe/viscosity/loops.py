"""Neighbour loops of the viscosity models: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import FLUID, approach, artificial_pair, sep, sep3

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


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
                x, y, z, r2 = sep3(pos, i, j, period)
                f = c * weight(np.sqrt(r2), re)
                f = f if r2 < re2 else 0.0
                a0 += f * (vel[j, 0] - u0)
                a1 += f * (vel[j, 1] - u1)
                if d == 3:
                    a2 += f * (vel[j, 2] - u2)
        else:
            for m in range(start[i], start[i + 1]):
                j = index[m]
                x, y, z, r2 = sep3(pos, i, j, period)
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
                x, y, z, r2 = sep3(pos, i, j, period)
                r = np.sqrt(r2)
                f = cv * weight(r, re_lap)
                f = f if r2 < rl2 else 0.0
                v0 += f * (vel_visc[j, 0] - w0)
                v1 += f * (vel_visc[j, 1] - w1)
                if d == 3:
                    v2 += f * (vel_visc[j, 2] - w2)
                dot = approach(vel, j, u0, u1, u2, x, y, z, d)
                # branch-free: a receding or distant pair adds an exact 0
                f = artificial_pair(k, dot, weight(r, re), r2, eps)
                f = f if (r2 < re2 and dot < 0.0) else 0.0
                a0 += f * x
                a1 += f * y
                a2 += f * z
            for m in range(short_end[i], start[i + 1]):
                j = index[m]
                x, y, z, r2 = sep3(pos, i, j, period)
                f = cv * weight(np.sqrt(r2), re_lap)
                f = f if r2 < rl2 else 0.0
                v0 += f * (vel_visc[j, 0] - w0)
                v1 += f * (vel_visc[j, 1] - w1)
                if d == 3:
                    v2 += f * (vel_visc[j, 2] - w2)
        else:  # free slip: wall and ghost neighbours do not enter the viscous sum
            for m in range(start[i], short_end[i]):
                j = index[m]
                x, y, z, r2 = sep3(pos, i, j, period)
                r = np.sqrt(r2)
                f = cv * weight(r, re_lap)
                f = f if (r2 < rl2 and kind[j] == FLUID) else 0.0
                v0 += f * (vel_visc[j, 0] - w0)
                v1 += f * (vel_visc[j, 1] - w1)
                if d == 3:
                    v2 += f * (vel_visc[j, 2] - w2)
                dot = approach(vel, j, u0, u1, u2, x, y, z, d)
                f = artificial_pair(k, dot, weight(r, re), r2, eps)
                f = f if (r2 < re2 and dot < 0.0) else 0.0
                a0 += f * x
                a1 += f * y
                a2 += f * z
            for m in range(short_end[i], start[i + 1]):
                j = index[m]
                x, y, z, r2 = sep3(pos, i, j, period)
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
            r2 = sep(pos, i, j, period, dx)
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
            r2 = sep(pos, i, j, period, dx)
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
            r2 = sep(pos, i, j, period, dx)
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
            r2 = sep(pos, i, j, period, dx)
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
