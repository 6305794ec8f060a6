"""A 2-D pose graph and its Gauss-Newton optimisation (sparse), for loop closures.

Nodes are poses (x [m], y [m], theta [rad]); an edge (i, j, z, Omega) says that pose j seen from
pose i is z, with information Omega (3x3). The error of an edge, in the frame of z, is

    e = z^-1 (+) (x_i^-1 (+) x_j)   ~   [R_z^T (R_i^T (t_j - t_i) - t_z),  th_j - th_i - th_z]

and the optimisation minimises sum e^T Omega e over all edges with node 0 held fixed, by
Gauss-Newton steps on the sparse normal equations (scipy.sparse), the Jacobians those of the
usual SE(2) edge (as in g2o's EdgeSE2). With a chain of odometry edges and a loop edge, the loop's
disagreement is spread over the chain in proportion to the chain edges' uncertainty.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.linalg import splu, spsolve

from omni_common.se2 import wrap_angle


def edge_errors(poses: np.ndarray, i: np.ndarray, j: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Errors (E, 3) of edges i -> j with measurements z (E, 3)."""
    xi, xj = poses[i], poses[j]
    ci, si = np.cos(xi[:, 2]), np.sin(xi[:, 2])
    cz, sz = np.cos(z[:, 2]), np.sin(z[:, 2])
    dx, dy = xj[:, 0] - xi[:, 0], xj[:, 1] - xi[:, 1]
    lx, ly = ci * dx + si * dy - z[:, 0], -si * dx + ci * dy - z[:, 1]   # R_i^T dt - t_z
    return np.stack([cz * lx + sz * ly, -sz * lx + cz * ly,
                     wrap_angle(xj[:, 2] - xi[:, 2] - z[:, 2])], axis=1)


def optimize(poses: np.ndarray, i: np.ndarray, j: np.ndarray, z: np.ndarray,
             info: np.ndarray, iterations: int = 10, tolerance: float = 1e-6) -> np.ndarray:
    """Optimised poses (K, 3) for edges i -> j (E,), measurements z (E, 3), information (E, 3, 3).

    Node 0 stays where it is. Stops after ``iterations`` or when no pose moves by more than
    ``tolerance`` [m, rad].
    """
    x = np.array(poses, dtype=np.float64)
    i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
    z = np.asarray(z, dtype=np.float64)
    k = len(x)
    for _ in range(iterations):
        h, grad = normal_equations(x, i, j, z, info)
        free = slice(3, 3 * k)  # node 0 fixed
        if k < 2:
            break
        delta = -spsolve(h[free, free].tocsc(), grad[free])
        x[1:] += delta.reshape(-1, 3)
        x[:, 2] = wrap_angle(x[:, 2])
        if np.max(np.abs(delta)) < tolerance:
            break
    return x


def normal_equations(x: np.ndarray, i: np.ndarray, j: np.ndarray, z: np.ndarray,
                     info: np.ndarray, gradient: bool = True):
    """(H (3K, 3K) sparse CSR, gradient (3K,) or None) of the edges' squared errors at poses
    ``x``: H = sum J^T Omega J, the gradient sum J^T Omega e (only if ``gradient``)."""
    k = len(x)
    a, b = _jacobians(x, i, j, z)
    rows, cols, vals = [], [], []
    for (m, jm), (n, jn) in (((i, a), (i, a)), ((i, a), (j, b)), ((j, b), (i, a)),
                             ((j, b), (j, b))):
        block = np.einsum("eki,ekl,elj->eij", jm, info, jn)           # J_m^T Omega J_n
        r = (3 * m)[:, None, None] + np.arange(3)[None, :, None]
        c = (3 * n)[:, None, None] + np.arange(3)[None, None, :]
        rows.append(np.broadcast_to(r, block.shape).ravel())
        cols.append(np.broadcast_to(c, block.shape).ravel())
        vals.append(block.ravel())
    grad = None
    if gradient:
        e = edge_errors(x, i, j, z)
        grad = np.zeros(3 * k)
        for m, jm in ((i, a), (j, b)):
            np.add.at(grad, (3 * m)[:, None] + np.arange(3),
                      np.einsum("eki,ekl,el->ei", jm, info, e))
    h = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(3 * k, 3 * k)).tocsr()
    return h, grad


def covariance(poses: np.ndarray, i: np.ndarray, j: np.ndarray, z: np.ndarray,
               info: np.ndarray, fixed: int, of: int) -> np.ndarray:
    """Covariance (3, 3), in the world frame, of pose ``of`` with pose ``fixed`` held where it
    is: how far the graph lets one move relative to the other, through every path between them
    (the inverse of the information matrix, linearised at ``poses``, without ``fixed``'s rows).
    Along a chain alone it is the chain's covariances propagated from ``fixed`` to ``of``; an
    edge that ties the two ends more closely (a loop closed since) shrinks it."""
    i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
    if fixed == of:
        return np.zeros((3, 3))
    # the nodes before ``lo`` hang from it alone (no edge crosses it): they add nothing to how
    # the others move relative to each other, and are left out
    lows, highs = np.minimum(i, j), np.maximum(i, j)
    lo = min(fixed, of)
    while True:
        cross = (lows < lo) & (highs > lo)
        if not cross.any():
            break
        lo = int(lows[cross].min())
    sel = lows >= lo
    h, _ = normal_equations(np.asarray(poses, dtype=np.float64)[lo:], i[sel] - lo,
                            j[sel] - lo, np.asarray(z)[sel], np.asarray(info)[sel],
                            gradient=False)
    keep = np.ones(h.shape[0], dtype=bool)
    keep[3 * (fixed - lo):3 * (fixed - lo) + 3] = False
    idx = np.flatnonzero(keep)
    at = int(np.searchsorted(idx, 3 * (of - lo)))
    rhs = np.zeros((len(idx), 3))
    rhs[at:at + 3] = np.eye(3)
    sol = splu(h[idx][:, idx].tocsc()).solve(rhs)
    out = sol[at:at + 3]
    return 0.5 * (out + out.T)


def _jacobians(x, i, j, z):
    """d e / d x_i and d e / d x_j, each (E, 3, 3)."""
    xi, xj = x[i], x[j]
    ci, si = np.cos(xi[:, 2]), np.sin(xi[:, 2])
    cz, sz = np.cos(z[:, 2]), np.sin(z[:, 2])
    dx, dy = xj[:, 0] - xi[:, 0], xj[:, 1] - xi[:, 1]
    n = len(i)
    rzt = np.zeros((n, 2, 2))
    rzt[:, 0, 0], rzt[:, 0, 1], rzt[:, 1, 0], rzt[:, 1, 1] = cz, sz, -sz, cz
    rit = np.zeros((n, 2, 2))
    rit[:, 0, 0], rit[:, 0, 1], rit[:, 1, 0], rit[:, 1, 1] = ci, si, -si, ci
    drit = np.zeros((n, 2, 2))  # d R_i^T / d theta_i
    drit[:, 0, 0], drit[:, 0, 1], drit[:, 1, 0], drit[:, 1, 1] = -si, ci, -ci, -si
    rr = np.einsum("eab,ebc->eac", rzt, rit)
    a = np.zeros((n, 3, 3))
    b = np.zeros((n, 3, 3))
    a[:, :2, :2] = -rr
    a[:, :2, 2] = np.einsum("eab,ebc,ec->ea", rzt, drit, np.stack([dx, dy], axis=1))
    a[:, 2, 2] = -1.0
    b[:, :2, :2] = rr
    b[:, 2, 2] = 1.0
    return a, b
