"""lepp: quality triangulation by Rivara's Longest-Edge Propagation Path algorithms."""
from .errors import InputError
from .trimesh import TriMesh
from .mesh2d import triangulate
from .mesh3d import TetMesh, tetrahedralize
from .io import read

__version__ = "0.1.0"
__all__ = ["triangulate", "tetrahedralize", "read", "TriMesh", "TetMesh", "InputError",
           "__version__"]
