"""The one compilation decorator of lepp.

Every kernel goes through :func:`njit`: nopython mode, cached on disk, and
fastmath *off* -- the exact predicates rely on IEEE-754 round-to-nearest
arithmetic that is neither reassociated nor contracted into fused
multiply-adds.

``refcount=False`` compiles a function without numba's reference counting
(numba's ``_nrt=False`` flag).  numba otherwise increments and decrements,
atomically, the reference count of every array argument on each call; in the
refinement kernels, whose small helpers take up to twenty arrays and run
millions of times, those atomic operations took about 65% of the run time
(measured with ``perf``).  A function compiled this way must neither allocate
an array nor return one (numba refuses the first at compile time; the second
would hand out an array nobody owns), so it is used only for functions that
read and write the arrays they are given and return scalars.  The flag is
always set explicitly, as numba compiles a callee that leaves it unset with
its caller's setting (an allocating callee of such a function would fail).
"""
import numba

_OPTIONS = dict(cache=True, fastmath=False, nogil=True, error_model="numpy")  # njit is nopython; no raise on 0-division


def njit(*args, refcount=True, **kwargs):
    """``numba.njit`` with lepp's fixed options (``inline`` etc. may be added)."""
    opts = dict(_OPTIONS)
    opts.update(kwargs)
    # always explicit: a callee without the flag would inherit its caller's
    opts["_nrt"] = bool(refcount)
    if len(args) == 1 and callable(args[0]):
        return numba.njit(**opts)(args[0])
    return numba.njit(*args, **opts)
