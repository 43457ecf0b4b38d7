"""The one way lepp imports an optional dependency.

``require("matplotlib", "plot")`` returns the module, or raises an ImportError that names
the extra to install (``pip install 'lepp[plot]'``) and what needed it.  Optional
dependencies are imported inside the function that needs them, never at import time.
"""
import importlib

# module -> the lepp extra that installs it (pyproject.toml [project.optional-dependencies])
EXTRAS = {
    "matplotlib": "plot",
    "meshio": "io",
    "h5py": "xdmf",
    "tqdm": "progress",
    "triangle": "bench",
}


def require(module, what=None):
    """Import `module` (a dotted name is fine: ``"matplotlib.pyplot"``) or raise
    ImportError naming the lepp extra that provides it.  `what` says what needed it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        extra = EXTRAS.get(top)
        hint = f"pip install 'lepp[{extra}]'" if extra else f"pip install {top}"
        need = f"{what} needs {top}" if what else f"{top} is needed"
        raise ImportError(f"{need}, which is not installed ({exc}); install it with: "
                          f"{hint}", name=top) from None


def available(module):
    """Whether `module` can be imported (without raising)."""
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True
