"""Second-order (6-node) triangles from a linear mesh: one node at the midpoint of every edge.

::

            2                 triangles6[t] = (a, b, c, m_bc, m_ca, m_ab)
           / \\
         4/   \\3               node 3: midpoint of the edge opposite corner 0 (b-c)
         /     \\               node 4: midpoint of the edge opposite corner 1 (c-a)
        0-------1              node 5: midpoint of the edge opposite corner 2 (a-b)
            5

This is the node order of Triangle's ``-o2`` switch (and of the ``triangle`` package's
``'o2'``).  A midpoint is shared by the two triangles on its edge, so the result is a
conforming quadratic mesh.  New nodes are numbered after the given points, in order of
first use: triangle by triangle, and within a triangle the edges opposite corners 2, 0, 1
(the order in which Triangle numbers them, so the same linear mesh gives the same node
numbers).  Pure numpy; no kernel.
"""
import numpy as np

__all__ = ["to_quadratic"]

# the edge opposite corner k joins corners (k + 1) % 3 and (k + 2) % 3
_OPPOSITE = np.array([[1, 2], [2, 0], [0, 1]])
_FIRST_USE = (2, 0, 1)          # numbering order of the three edges of a triangle


def to_quadratic(points, triangles, return_edges=False):
    """6-node triangles with shared midpoint nodes.

    Parameters
    ----------
    points : array_like, float, shape (n, 2) (or (n, d): any dimension works)
    triangles : array_like, int, shape (t, 3)
        Corner indices (counter-clockwise in lepp's meshes; the order is kept as given).
    return_edges : bool
        Also return, for every new node, the two corner indices of its edge.

    Returns
    -------
    points : float64, shape (n + m, d)
        The given points first (unchanged, in order), then the m edge midpoints.
    triangles6 : same integer dtype as `triangles` (int64 if it is not integer),
        shape (t, 6): the corners, then the midpoints of the edges opposite corners 0, 1, 2.
    edges : int64, shape (m, 2), only with `return_edges`
        The endpoints (smaller index first) of the edge of node n + i, row i.

    Raises
    ------
    ValueError
        When `triangles` is not (t, 3) or refers to a point that does not exist.
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2:
        raise ValueError(f"points must have shape (n, d), got {P.shape}")
    T_in = np.asarray(triangles)
    if T_in.size == 0:
        T_in = T_in.reshape(0, 3)
    if T_in.ndim != 2 or T_in.shape[1] != 3:
        raise ValueError(f"triangles must have shape (t, 3), got {T_in.shape}")
    out_dtype = T_in.dtype if np.issubdtype(T_in.dtype, np.integer) else np.int64
    T = T_in.astype(np.int64)
    n, t = len(P), len(T)
    if t and (T.min() < 0 or T.max() >= n):
        raise ValueError(f"triangles refer to points outside 0..{n - 1}")
    # the 3t edges in numbering order: (triangle, corner k in 2, 0, 1)
    corner = np.tile(np.array(_FIRST_USE), t)
    tri = np.repeat(np.arange(t), 3)
    ends = T[tri[:, None], _OPPOSITE[corner]]                  # (3t, 2)
    key = np.sort(ends, axis=1)
    uniq, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    # number the unique edges by first use
    rank = np.empty(len(uniq), np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(uniq))
    node = n + rank[inverse]                                    # node of each of the 3t edges
    edges = uniq[np.argsort(rank)]
    T6 = np.empty((t, 6), np.int64)
    T6[:, :3] = T
    T6[tri, 3 + corner] = node
    mid = 0.5 * (P[edges[:, 0]] + P[edges[:, 1]])
    P6 = np.vstack([P, mid]) if len(mid) else P.copy()
    T6 = T6.astype(out_dtype)
    if return_edges:
        return P6, T6, edges
    return P6, T6
