"""The fixed-size PPE system built the long way: the reduced matrix of the unknowns embedded
in a system with one row per pressure target (the reference the one-pass assembly of
:func:`mpsframe.pressure.ppe.assemble` is tested against)."""

import numpy as np


def _embed(indptr, indices, data, pos, m_full, identity):
    """CSR arrays of the reduced matrix placed at rows/columns ``pos`` of an
    m_full x m_full matrix whose other rows are ``identity`` * e_i."""
    m = pos.shape[0]
    is_row = np.full(m_full, -1, np.int64)
    for t in range(m):
        is_row[pos[t]] = t
    nnz = indptr[m] + (m_full - m)
    out_ptr = np.empty(m_full + 1, np.int64)
    out_idx = np.empty(nnz, np.int32)
    out_dat = np.empty(nnz)
    out_ptr[0] = 0
    q = 0
    for r in range(m_full):
        t = is_row[r]
        if t < 0:
            out_idx[q] = r
            out_dat[q] = identity
            q += 1
        else:
            for p in range(indptr[t], indptr[t + 1]):
                out_idx[q] = pos[indices[p]]
                out_dat[q] = data[p]
                q += 1
        out_ptr[r + 1] = q
    return out_ptr, out_idx, out_dat


def fixed_size_system(A, diag, b, x0, pos, m_full):
    """The PPE of the unknowns embedded in a system with one row per pressure target.

    ``pos[t]``: the target index of unknown t (increasing). The free-surface
    (Dirichlet) targets become identity rows d e_i with right-hand side 0 (the
    system is solved for p - p_s, zero there), d = the mean diagonal of the unknowns
    so that those rows do not widen the spectrum; their columns are empty, so the
    matrix stays symmetric positive definite and its unknown block is A unchanged:
    the solution on the unknowns is that of A x = b, and the norms of b and of the
    residual are the same. Returns (A_full, diag_full, b_full, x0_full).
    """
    import scipy.sparse as sp

    identity = float(diag.mean()) if diag.shape[0] else 1.0
    ptr, idx, dat = _embed(A.indptr, A.indices, A.data, pos, m_full, identity)
    A_full = sp.csr_matrix((dat, idx, ptr), shape=(m_full, m_full))
    diag_full = np.full(m_full, identity)
    diag_full[pos] = diag
    b_full = np.zeros(m_full)
    b_full[pos] = b
    x0_full = None
    if x0 is not None:
        x0_full = np.zeros(m_full)
        x0_full[pos] = x0
    return A_full, diag_full, b_full, x0_full
