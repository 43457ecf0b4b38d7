"""Kernel outcomes: every overflow is a FULL the drivers grow and resume from, so the mesh
does not depend on the buffer sizes; frozen mesh hashes of the benchmark set (the kernel
rework of issue 10 changed no output); an internal failure never returns a mesh."""
import hashlib

import numpy as np
import pytest

import lepp
import lepp.mesh2d as M
import lepp._driver as D
from lepp import examples
from lepp._codes import OK, FULL, LAWSON_STAR
from lepp.tri.delaunay import lawson, legalize_all

# sha256[:16] of (points, triangles, segments, segment_markers, neighbors), measured on
# the code before the rework (commit 7a92fcd) and unchanged after it
FROZEN = {
    'square40/cdt': 'bfde92bbf5c6580f',
    'square40/ordered/midpoint': '45d94965b3bda19d',
    'square40/ordered/centroid': '7d5ccb168f61074f',
    'square40/non-ordered/midpoint': 'fc3129a23441d11e',
    'square40/non-ordered/centroid': '0d04f2b2bce8e175',
    'square40/all-triangles/midpoint': 'c526080a848d1c18',
    'square40/all-triangles/centroid': '45cf175c126032df',
    'square400/cdt': 'a5a5b9133f561149',
    'square400/ordered/midpoint': 'e7d238ce0fab08ac',
    'square400/ordered/centroid': '62f3c229c6a05bfc',
    'square400/non-ordered/midpoint': 'f01f66e33069b76a',
    'square400/non-ordered/centroid': '67742777c30d1403',
    'square400/all-triangles/midpoint': '9ad475b8c2c12e23',
    'square400/all-triangles/centroid': '5a3b4f2b3da1770d',
    'A/cdt': '222e1329dc61ff36',
    'A/ordered/midpoint': '5006cb6d89d6d7bc',
    'A/ordered/centroid': 'e8204c8f96b20f70',
    'A/non-ordered/midpoint': 'a46a7057578f072b',
    'A/non-ordered/centroid': '5bf83d51133317e8',
    'A/all-triangles/midpoint': '522faf7caf2159bc',
    'A/all-triangles/centroid': 'f836ad9b8a21a7cf',
    'l_shape/cdt': '66fb6fbd578b6e56',
    'l_shape/ordered/midpoint': '66fb6fbd578b6e56',
    'l_shape/ordered/centroid': '66fb6fbd578b6e56',
    'l_shape/non-ordered/midpoint': '66fb6fbd578b6e56',
    'l_shape/non-ordered/centroid': '66fb6fbd578b6e56',
    'l_shape/all-triangles/midpoint': '66fb6fbd578b6e56',
    'l_shape/all-triangles/centroid': '66fb6fbd578b6e56',
    'plate/cdt': 'b77318a69c0bd60a',
    'plate/ordered/midpoint': '4818acab88e6fe98',
    'plate/ordered/centroid': '981aba4314c22923',
    'plate/non-ordered/midpoint': 'e311b058e25d3cb0',
    'plate/non-ordered/centroid': 'bb739360e13359f2',
    'plate/all-triangles/midpoint': 'c9462764a3cfbfd2',
    'plate/all-triangles/centroid': 'd0efed3f38450376',
    'comb/cdt': '157b8a2738ef0a53',
    'comb/ordered/midpoint': '3fe3e3c36f6b5dbf',
    'comb/ordered/centroid': 'de32faf433cb1adc',
    'comb/non-ordered/midpoint': '3489738477c09a81',
    'comb/non-ordered/centroid': '83eb36cc8e06b476',
    'comb/all-triangles/midpoint': 'c3dd33d79f91cdf7',
    'comb/all-triangles/centroid': 'd79a2bb6c93e4c7d',
    'interior_edge/cdt': '636be2bb646b8864',
    'interior_edge/ordered/midpoint': 'e8ae53804f1a8239',
    'interior_edge/ordered/centroid': 'e8ae53804f1a8239',
    'interior_edge/non-ordered/midpoint': '699fa9098afa5575',
    'interior_edge/non-ordered/centroid': '699fa9098afa5575',
    'interior_edge/all-triangles/midpoint': '699fa9098afa5575',
    'interior_edge/all-triangles/centroid': '699fa9098afa5575',
    'coastline8/cdt': '8896c37a79b94c43',
    'coastline8/30': '22a09d9a23994da7'
}

# the same meshes with the cleanup after refinement (lepp.tri.thin, on by default), frozen
# after test_cleanup_meshes_pass_every_checker passed on them (branch thin)
FROZEN_CLEANUP = {
    'square40/ordered/midpoint': 'f5d0be4a2888ea73',
    'square40/ordered/centroid': 'c4896172b531ec89',
    'square40/non-ordered/midpoint': 'f709a6043f553fbc',
    'square40/non-ordered/centroid': 'd82d12a6550b7b3b',
    'square40/all-triangles/midpoint': 'dec3742786baf090',
    'square40/all-triangles/centroid': '45cf175c126032df',
    'square400/ordered/midpoint': 'b37b4db7e07ff0bd',
    'square400/ordered/centroid': 'bc857fcce068170e',
    'square400/non-ordered/midpoint': '9afa8e5e506c1b2c',
    'square400/non-ordered/centroid': '709d8d0152e73d13',
    'square400/all-triangles/midpoint': 'f3077ec20d5fd54f',
    'square400/all-triangles/centroid': 'a3fe7e217ed13369',
    'A/ordered/midpoint': 'c4bf3e1bf4c535cf',
    'A/ordered/centroid': '9418b410e5ac2809',
    'A/non-ordered/midpoint': '64daab7201242a2f',
    'A/non-ordered/centroid': '24798f0242a4fc08',
    'A/all-triangles/midpoint': 'dec5b5e4e41ba4cc',
    'A/all-triangles/centroid': '268eb6194799979a',
    'l_shape/ordered/midpoint': '66fb6fbd578b6e56',
    'l_shape/ordered/centroid': '66fb6fbd578b6e56',
    'l_shape/non-ordered/midpoint': '66fb6fbd578b6e56',
    'l_shape/non-ordered/centroid': '66fb6fbd578b6e56',
    'l_shape/all-triangles/midpoint': '66fb6fbd578b6e56',
    'l_shape/all-triangles/centroid': '66fb6fbd578b6e56',
    'plate/ordered/midpoint': '6c87eb329712e1af',
    'plate/ordered/centroid': 'e8146fbb01ab9bf3',
    'plate/non-ordered/midpoint': '80118e87b9c27013',
    'plate/non-ordered/centroid': '33dfc4a92fb58cdc',
    'plate/all-triangles/midpoint': 'cf663b91ac6cee26',
    'plate/all-triangles/centroid': '63b0ac9b26f0761c',
    'comb/ordered/midpoint': '9f706e31a1b77b34',
    'comb/ordered/centroid': 'a91fc92e0f700f92',
    'comb/non-ordered/midpoint': 'dc430b18e363d28f',
    'comb/non-ordered/centroid': '8273e39a528e80a1',
    'comb/all-triangles/midpoint': '10f6bd282134bd49',
    'comb/all-triangles/centroid': '267de6cbf793fab0',
    'interior_edge/ordered/midpoint': '9449d7c2ae3c6d86',
    'interior_edge/ordered/centroid': '9449d7c2ae3c6d86',
    'interior_edge/non-ordered/midpoint': '84da44ee7a6d2520',
    'interior_edge/non-ordered/centroid': '84da44ee7a6d2520',
    'interior_edge/all-triangles/midpoint': '84da44ee7a6d2520',
    'interior_edge/all-triangles/centroid': '84da44ee7a6d2520',
    'coastline8/30': 'b070b4888d0e2173',
}


def digest(m):
    h = hashlib.sha256()
    for a in (m.points, m.triangles, m.segments, m.segment_markers, m.neighbors):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def mesh_of(key, cleanup=False):
    """The mesh of a FROZEN key: the paper's algorithms alone (cleanup=False: the
    refinement kernels' output, frozen before the cleanup existed), or with the cleanup
    after refinement (FROZEN_CLEANUP)."""
    name, rest = key.split("/", 1)
    if name == "coastline8":
        d = examples.synthetic_coastline(8)
        opts = {} if rest == "cdt" else {"min_angle": 30, "cleanup": cleanup}
        return lepp.triangulate(d["vertices"], d["segments"], **opts)
    d = examples.get(name)
    if rest == "cdt":
        return lepp.triangulate(d["vertices"], d.get("segments"), d.get("holes"))
    variant, point = rest.split("/")
    return lepp.triangulate(d["vertices"], d.get("segments"), d.get("holes"), min_angle=30,
                            variant=variant, point=point, cleanup=cleanup)


@pytest.fixture
def tiny(monkeypatch):
    """Every driver buffer starts with one entry: every FULL path runs."""
    monkeypatch.setattr(D, "INITIAL_CAPACITY", 1)


@pytest.mark.parametrize("key", sorted(FROZEN))
def test_frozen_hashes(key):
    assert digest(mesh_of(key)) == FROZEN[key]


@pytest.mark.parametrize("key", sorted(FROZEN))
def test_tiny_buffers_same_mesh(tiny, key):
    assert digest(mesh_of(key)) == FROZEN[key]


@pytest.mark.parametrize("key", sorted(FROZEN_CLEANUP))
def test_cleanup_meshes_pass_every_checker(key):
    """The frozen meshes with the cleanup: first the independent checker (orientation,
    conformity, input vertices, segments covered, constrained Delaunay, area, the angle
    bound with the exemptions re-derived), then the hash."""
    from conftest import assert_valid, pslg_of
    m = mesh_of(key, cleanup=True)
    name = key.split("/", 1)[0]
    ex = examples.synthetic_coastline(8) if name == "coastline8" else examples.get(name)
    assert m.report["stopped"] == "done" and m.complete
    assert_valid(m, pslg_of(ex), refined=True, min_angle=30)
    plain = mesh_of(key)
    assert len(m.points) == len(plain.points) - m.report["removed"]
    assert digest(m) == FROZEN_CLEANUP[key]


@pytest.mark.parametrize("key", sorted(FROZEN_CLEANUP))
def test_tiny_buffers_same_mesh_cleanup(tiny, key):
    assert digest(mesh_of(key, cleanup=True)) == FROZEN_CLEANUP[key]


def _soup(n, seed):
    """n random segments in the unit square: many crossings, long recovery walks."""
    rng = np.random.default_rng(seed)
    xy = rng.random((2 * n, 2))
    return xy, np.c_[np.arange(n), np.arange(n, 2 * n)]


@pytest.mark.parametrize("opts", [{}, {"min_angle": 25}, {"min_angle": 30, "max_area": 1e-3,
                                                          "trace": True},
                                  {"min_angle": 28, "variant": "non-ordered", "trace": True},
                                  {"min_angle": 28, "variant": "all-triangles"}])
def test_tiny_buffers_many_segments(monkeypatch, opts):
    xy, seg = _soup(60, 4)
    ref = lepp.triangulate(xy, seg, **opts)
    monkeypatch.setattr(D, "INITIAL_CAPACITY", 1)
    m = lepp.triangulate(xy, seg, **opts)
    assert digest(m) == digest(ref)
    assert m.report.get("inserted") == ref.report.get("inserted")
    if opts.get("trace"):
        for k in ("vertices", "min_angle", "bins"):
            assert np.array_equal(m.trace[k], ref.trace[k])


def test_lawson_resumes_after_full():
    """lawson with a tiny stack returns FULL before taking an entry; grown (entries kept)
    and called again it makes the same flips as with a large stack."""
    rng = np.random.default_rng(1)
    xy = rng.random((300, 2))
    m = lepp.triangulate(xy)
    st = M.build_cdt(xy)
    # scramble: undo Delaunay by flipping every other free edge, then legalise again
    from lepp.tri.topology import flip
    from lepp.tri.mesh import nxt, prv
    from lepp.predicates import orient2d

    def scrambled():
        s = M.build_cdt(xy)
        for e in range(0, 3 * s.n_tri, 7):
            f = s.TW[e]
            if f < 0 or s.C[e] != 0 or not s.ALIVE[e // 3] or not s.ALIVE[f // 3]:
                continue
            a, b = s.V[e], s.V[nxt(e)]
            c, d = s.V[prv(e)], s.V[prv(f)]
            o1 = orient2d(*s.P[c], *s.P[d], *s.P[a])
            o2 = orient2d(*s.P[c], *s.P[d], *s.P[b])
            if o1 * o2 < 0:
                flip(s.V, s.TW, s.C, s.VE, e)
        return s

    big = scrambled()
    code, ns, flips_big = legalize_all(big.mesh, big.n_tri, np.empty(100000, np.int32))
    assert code == OK and flips_big > 0
    small = scrambled()
    e = np.arange(3 * small.n_tri)
    free = (small.TW[e] > e) & (small.C[e] == 0) & (small.ALIVE[e // 3] != 0)
    stack = np.empty(int(free.sum()), np.int32)   # the initial edges and not one more
    code, ns, flips = legalize_all(small.mesh, small.n_tri, stack)
    fulls = 0
    while code == FULL:
        fulls += 1
        grown = np.empty(len(stack) + 4, np.int32)   # the least growth: many resumptions
        grown[:ns] = stack[:ns]
        stack = grown
        code, ns, f = lawson(small.mesh, stack, ns, LAWSON_STAR)
        flips += f
    assert code == OK and fulls > 0
    assert flips == flips_big
    assert np.array_equal(small.V, big.V) and np.array_equal(small.TW, big.TW)
    assert len(m.triangles) > 0 and st.n_tri > 0


def test_tiny_coordinates_never_a_wrong_mesh():
    """Coordinates whose products underflow (1e-170 beside 1): the predicates are not
    exact there, a Lawson flip folds a quadrilateral and segment recovery then fails
    (FAILED).  Whatever the front end does about the range, the call must raise, or
    return a valid mesh -- never an inverted triangle."""
    pts = [[0, 0], [1, 0], [0, 1], [1e-170, 1e-170], [2e-170, 1e-170], [1e-170, 3e-170],
           [1, 1]]
    try:
        m = lepp.triangulate(pts)
    except (lepp.InputError, RuntimeError):
        return
    P = m.points[m.triangles]
    d1 = P[:, 1] - P[:, 0]
    d2 = P[:, 2] - P[:, 0]
    assert np.all(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] > 0)
