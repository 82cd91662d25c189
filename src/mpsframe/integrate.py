"""Per-step array updates of the time integrator, as numba loops over index arrays.

Kept out of numpy fancy indexing, which copies on every ``a[idx] += b[idx]``.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def set_body_force(acc, targets, force):
    """acc_i = force (gravity + body force) for i in targets."""
    d = acc.shape[1]
    for t in range(targets.shape[0]):
        i = targets[t]
        for k in range(d):
            acc[i, k] = force[k]


@njit(cache=True)
def predict(pos, vel, acc, targets, dt):
    """u* = u + dt a ; r* = r + dt u* (seed eq. 3.10). Returns max |dt u*| [m]."""
    d = pos.shape[1]
    dmax = 0.0
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for k in range(d):
            vel[i, k] += dt * acc[i, k]
            dx = dt * vel[i, k]
            pos[i, k] += dx
            s += dx * dx
        if s > dmax:
            dmax = s
    return np.sqrt(dmax)


@njit(cache=True)
def correct(pos, vel, grad, targets, dt, rho):
    """u^{n+1} = u* - (dt/rho) grad p ; r^{n+1} = r* + dt (u^{n+1} - u*) (seed eqs. 3.7, 3.9)."""
    d = pos.shape[1]
    c = -dt / rho
    for t in range(targets.shape[0]):
        i = targets[t]
        for k in range(d):
            dv = c * grad[i, k]
            vel[i, k] += dv
            pos[i, k] += dt * dv


@njit(cache=True)
def displace(pos, dr, targets):
    """r_i += dr_i for i in targets (a particle shift). Returns max |dr_i| [m]."""
    d = pos.shape[1]
    dmax = 0.0
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for k in range(d):
            pos[i, k] += dr[i, k]
            s += dr[i, k] * dr[i, k]
        if s > dmax:
            dmax = s
    return np.sqrt(dmax)


@njit(cache=True)
def max_speed(vel, targets):
    """max_i |u_i| over targets [m s-1]."""
    d = vel.shape[1]
    m = 0.0
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for k in range(d):
            s += vel[i, k] * vel[i, k]
        if s > m:
            m = s
    return np.sqrt(m)


@njit(cache=True)
def max_displacement(pos, ref, targets, period):
    """max_i |r_i - ref_i| (minimum image on periodic axes) [m]: the Verlet-list skin check."""
    d = pos.shape[1]
    m = 0.0
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for k in range(d):
            dx = pos[i, k] - ref[i, k]
            if period[k] > 0.0:
                dx -= period[k] * np.rint(dx / period[k])
            s += dx * dx
        if s > m:
            m = s
    return np.sqrt(m)


@njit(cache=True)
def find_failure(pos, vel, p, n, targets, lo, hi, period, n_max):
    """First failing particle and the failure code, or (-1, 0).

    Codes: 1 non-finite state; 2 below/left of the fluid box on some axis (crossed a
    wall); 3 above the box on the vertical axis (left the domain); 4 beyond the box
    on a horizontal axis (crossed a wall); 5 number density above n_max.
    """
    d = pos.shape[1]
    for t in range(targets.shape[0]):
        i = targets[t]
        ok = np.isfinite(p[i])
        for k in range(d):
            ok = ok and np.isfinite(pos[i, k]) and np.isfinite(vel[i, k])
        if not ok:
            return i, 1
        for k in range(d):
            if period[k] > 0.0:
                continue
            if pos[i, k] < lo[k]:
                return i, 2
            if pos[i, k] > hi[k]:
                return i, (3 if k == d - 1 else 4)
        if n[i] > n_max:
            return i, 5
    return -1, 0
