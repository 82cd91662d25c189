"""The sensors' loops (template; specialised per kernel by :func:`mpsframe.operators.generate.load_loops`).

Kernel sums at sensing points and the pair forces of the fluid on a body's
particles. Serial and strict (no fast-math): a sensor samples a few points, and
its series must be reproducible bit for bit across a restart.

Do not import this module directly: the line marked KERNEL-IMPORT is replaced
by the chosen kernel's import when the module is generated.
"""

import numpy as np
from numba import njit

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT


@njit(cache=True)
def _separation(pos, j, x, period, dx):
    """dx = r_j - x (minimum image along periodic axes); returns |dx|**2."""
    r2 = 0.0
    for k in range(pos.shape[1]):
        v = pos[j, k] - x[k]
        if period[k] > 0.0:
            v -= period[k] * np.rint(v / period[k])
        dx[k] = v
        r2 += v * v
    return r2


@njit(cache=True)
def face_sums(points, lo, hi, pos, fluid, values, radius, rmin, period, wsum, wvsum):
    """At each point x_p of a face: wsum_p = sum_j w(|x_p - x_j|, radius), wvsum_p = sum_j w values_j.

    j runs over the particles ``fluid`` closer than ``radius``; a particle farther
    than ``radius`` from the box [lo, hi] around the points is skipped at once.
    Distances below ``rmin`` count as ``rmin`` (a singular kernel at a point that
    coincides with a particle); ``period[k] > 0``: minimum image.
    """
    d = pos.shape[1]
    centre = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo) + radius
    dx = np.empty(d)
    r2max = radius * radius
    for p in range(points.shape[0]):
        wsum[p] = 0.0
        wvsum[p] = 0.0
    for t in range(fluid.shape[0]):
        j = fluid[t]
        _separation(pos, j, centre, period, dx)
        outside = False
        for k in range(d):
            if abs(dx[k]) > half[k]:
                outside = True
        if outside:
            continue
        for p in range(points.shape[0]):
            r2 = _separation(pos, j, points[p], period, dx)
            if r2 < r2max:
                w = weight(max(np.sqrt(r2), rmin), radius)
                wsum[p] += w
                wvsum[p] += w * values[j]


@njit(cache=True)
def line_density(foot, z0, dz, pos, fluid, radius, rmin, period, out):
    """Number density n_k = sum_j w(|x_k - x_j|, radius) at the points x_k = (foot, z0 + (k + 1/2) dz)
    of a vertical line (k < len(out)); j over the particles ``fluid``; ``foot`` the horizontal
    position. Each particle visits only the points within ``radius`` of it."""
    d = pos.shape[1]
    h = d - 1
    nz = out.shape[0]
    r2max = radius * radius
    for k in range(nz):
        out[k] = 0.0
    for t in range(fluid.shape[0]):
        j = fluid[t]
        rh2 = 0.0
        for k in range(h):
            v = pos[j, k] - foot[k]
            if period[k] > 0.0:
                v -= period[k] * np.rint(v / period[k])
            rh2 += v * v
        if rh2 >= r2max:
            continue
        zj = pos[j, h]
        first = max(0, int(np.floor((zj - radius - z0) / dz - 0.5)))
        last = min(nz - 1, int(np.ceil((zj + radius - z0) / dz - 0.5)))
        for k in range(first, last + 1):
            v = zj - (z0 + (k + 0.5) * dz)
            r2 = rh2 + v * v
            if r2 < r2max:
                out[k] += weight(max(np.sqrt(r2), rmin), radius)


@njit(cache=True)
def body_forces(pos, vel, p, kind, fluid_code, body, start, index, re, re_lap, cp, cv, body_vel, period, fp, fv):
    """Pair forces of the fluid on each body particle i (rows of ``body``), per particle.

    fp_i = cp sum_j (p_i + p_j) (r_i - r_j) / |r_i - r_j|**2 w(|r_ij|, re)
    fv_i = cv sum_j (u_j - u_i) w(|r_ij|, re_lap)

    over the fluid neighbours j of i in the CSR list (``start``, ``index``);
    ``body_vel`` is u_i of the body particles.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    rl2 = re_lap * re_lap
    for b in range(body.shape[0]):
        i = body[b]
        for k in range(d):
            fp[b, k] = 0.0
            fv[b, k] = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            if kind[j] != fluid_code:
                continue
            r2 = 0.0
            for k in range(d):
                x = pos[i, k] - pos[j, k]
                if period[k] > 0.0:
                    x -= period[k] * np.rint(x / period[k])
                dx[k] = x
                r2 += x * x
            if r2 == 0.0:
                continue
            r = np.sqrt(r2)
            if r2 < re2:
                c = cp * (p[i] + p[j]) * weight(r, re) / r2
                for k in range(d):
                    fp[b, k] += c * dx[k]
            if r2 < rl2:
                c = cv * weight(r, re_lap)
                for k in range(d):
                    fv[b, k] += c * (vel[j, k] - body_vel[b, k])
