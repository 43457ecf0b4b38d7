"""A program that uses a library (meshlib) which itself does ``import triangle``; run
with ``sys.modules["triangle"]`` pointing to the implementation under test."""
# run-with: sys.modules
import numpy as np

import meshlib

square = [[0, 0], [2, 0], [2, 2], [0, 2]]
t = np.linspace(0, 2 * np.pi, 20, endpoint=False)
hole = np.column_stack([1 + 0.5 * np.cos(t), 1 + 0.5 * np.sin(-t)])
poly = meshlib.Polygon(square, holes=[hole], marker=7, hole_marker=9)

m1 = meshlib.generate(poly, min_angle=30, max_area=0.01, neighbors=True)
expected = 4.0 - 20 * 0.5 * 0.25 * np.sin(2 * np.pi / 20)
assert abs(m1.area() - expected) < 1e-9
assert sorted(m1.facets) == [7, 9]
assert abs(m1.boundary_length(7) - 8.0) < 1e-9
perimeter = 20 * 2 * 0.5 * np.sin(np.pi / 20)
assert abs(m1.boundary_length(9) - perimeter) < 1e-9
assert m1.raw["neighbors"].shape == m1.cells.shape

m2 = meshlib.generate(poly, min_angle=25, order=2)
assert m2.cells.shape[1] == 6 and abs(m2.area() - expected) < 1e-9

m3 = meshlib.generate(poly, conforming=True)
assert abs(m3.area() - expected) < 1e-9

hull = meshlib.hull_of(np.random.default_rng(1).random((50, 2)))
assert hull.shape[1] == 2
print(f"meshlib: {len(m1.points)}, {len(m2.points)}, {len(m3.points)} points")
