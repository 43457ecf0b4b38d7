"""GIS: mesh a lake polygon with islands, in projected coordinates (metres, UTM-like),
as a hydrodynamics pre-processor would.  The rings come as (x, y) lists, the first
exterior, the rest interiors; hole seeds are points inside each island; the maximum
area is formatted into the switch string from a float (which can give '1e-05'-style
text: Triangle reads only digits and a point)."""
import numpy as np
import triangle


def wobbly_ring(cx, cy, r, n, seed, amp=0.15):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rr = r * (1 + amp * np.sin(3 * t) + 0.05 * rng.standard_normal(n))
    return np.column_stack([cx + rr * np.cos(t), cy + rr * np.sin(t)])


def shoelace(ring):
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def polygon_to_pslg(exterior, interiors):
    verts, segs, holes = [], [], []
    for k, ring in enumerate([exterior] + interiors):
        start = sum(len(v) for v in verts)
        n = len(ring)
        verts.append(ring)
        segs.append(np.column_stack([start + np.arange(n), start + (np.arange(n) + 1) % n]))
        if k > 0:
            holes.append(ring.mean(axis=0))      # islands here are star-shaped
    return {"vertices": np.vstack(verts), "segments": np.vstack(segs),
            "holes": np.array(holes)}


x0, y0 = 512000.0, 6650000.0                      # UTM zone, metres
lake = wobbly_ring(x0, y0, 3000.0, 160, seed=1)
islands = [wobbly_ring(x0 - 900, y0 + 400, 300.0, 40, seed=2),
           wobbly_ring(x0 + 1000, y0 - 600, 450.0, 48, seed=3)]
pslg = polygon_to_pslg(lake, islands)

max_area_km2 = 0.08
opts = f"pq28a{max_area_km2 * 1e6:.0f}"           # 'pq28a80000'
mesh = triangle.triangulate(pslg, opts)
P, T = mesh["vertices"], mesh["triangles"]
a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
water = shoelace(lake) - sum(abs(shoelace(r)) for r in islands)
print(f"{len(P)} vertices, {len(T)} triangles, area {area.sum():.6e} m2 of {water:.6e}")
assert abs(area.sum() - water) < 1e-6 * water
assert area.max() <= max_area_km2 * 1e6 * (1 + 1e-9)
assert np.all(area > 0)
# no triangle inside an island
cen = P[T].mean(axis=1)
for r in islands:
    d = np.hypot(*(cen - r.mean(axis=0)).T)
    assert np.all(d > 0.6 * np.hypot(*(r - r.mean(axis=0)).T).min())

# a coarse mesh with a tiny area in normalised coordinates: f-strings give '1e-05'
scale = 3000.0
norm = dict(pslg, vertices=(pslg["vertices"] - [x0, y0]) / scale,
            holes=(pslg["holes"] - [x0, y0]) / scale)
tiny = 1e-05
coarse = triangle.triangulate(norm, f"pa{tiny}")   # read by Triangle as 'pa1' + 'e'
assert "edges" in coarse                           # the 'e' switch
assert len(coarse["vertices"]) == len(norm["vertices"])   # a1: nothing to refine
