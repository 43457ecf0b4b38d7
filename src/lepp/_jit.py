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
from numba.core import types as _types

_OPTIONS = dict(cache=True, fastmath=False, nogil=True, error_model="numpy")  # njit is nopython; no raise on 0-division


def njit(*args, refcount=True, **kwargs):
    """``numba.njit`` with lepp's fixed options (``inline`` etc. may be added)."""
    opts = dict(_OPTIONS)
    opts.update(kwargs)
    # always explicit: a callee without the flag would inherit its caller's
    opts["_nrt"] = bool(refcount)
    if len(args) == 1 and callable(args[0]):
        return _one_compilation(numba.njit(**opts)(args[0]))
    dec = numba.njit(*args, **opts)
    if callable(dec) and not isinstance(dec, numba.core.dispatcher.Dispatcher):
        return lambda f: _one_compilation(dec(f))
    return dec


def _widen(ty):
    ty = _types.unliteral(ty)
    if isinstance(ty, _types.Integer) and ty.signed:
        return _types.int64
    return ty


def _one_compilation(disp):
    """Compile `disp` once for every jitted caller: numba specialises a callee on each
    literal constant and on each integer width it is called with (a kernel reached with
    an int32 index read from an array and an int64 from a loop compiles twice, with its
    whole call tree).  Calls from compiled code are typed with literals dropped and
    signed integers widened to int64 (value-preserving; the call site converts), which
    took a fifth off the cold start.  Calls from Python are not affected."""
    orig = getattr(disp, "get_call_template", None)
    if orig is None:  # a numba without the hook: plain behaviour
        return disp

    def get_call_template(args, kws):
        return orig(tuple(_widen(a) for a in args), {k: _widen(v) for k, v in kws.items()})

    disp.get_call_template = get_call_template
    return disp
