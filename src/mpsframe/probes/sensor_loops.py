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
def point_sums(points, pos, cand, values, radius, rmin, period, wsum, wvsum):
    """At each point x_p: wsum_p = sum_j w(|x_p - x_j|, radius), wvsum_p = sum_j w values_j.

    The sums run over the particles ``cand`` (indices into ``pos``) closer than
    ``radius``; distances below ``rmin`` count as ``rmin`` (a singular kernel at a
    point that coincides with a particle); ``period[k] > 0``: minimum image.
    """
    d = pos.shape[1]
    r2max = radius * radius
    for p in range(points.shape[0]):
        sw = 0.0
        swv = 0.0
        for t in range(cand.shape[0]):
            j = cand[t]
            r2 = 0.0
            for k in range(d):
                dx = pos[j, k] - points[p, k]
                if period[k] > 0.0:
                    dx -= period[k] * np.rint(dx / period[k])
                r2 += dx * dx
            if r2 < r2max:
                w = weight(max(np.sqrt(r2), rmin), radius)
                sw += w
                swv += w * values[j]
        wsum[p] = sw
        wvsum[p] = swv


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
