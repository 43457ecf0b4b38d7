"""The 3D engine: tetrahedralization kernels over flat arrays (see tet/mesh.py)."""
