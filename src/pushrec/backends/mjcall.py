"""MuJoCo's C functions, callable from compiled kernels.

A call through the Python bindings costs 1–3 µs of argument conversion for microseconds or
less of work; a control tick makes a dozen such calls. Declared here as external symbols of
the MuJoCo library the bindings load, a kernel (:mod:`pushrec.backends.mjmodel`) makes the
same calls, in the same order, for the cost of one. Their results are the bindings' to the
bit: they are the same C functions on the same ``mjModel``/``mjData``
(``MjModel._address``, ``MjData._address``), which :class:`~pushrec.backends.mjmodel.ModelView`
checks once when it is built.

The symbols are resolved by name when a kernel is compiled or loaded from numba's cache, so
the library is loaded into LLVM's symbol table when this module is imported. Pointers are
passed as addresses (``uint64``: ``array.ctypes.data`` in a kernel); the signatures are
those of ``mujoco.h`` for the MuJoCo 3 releases ``pyproject.toml`` admits.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import llvmlite.binding as llvm
import mujoco
from numba import types
from numba.extending import intrinsic


def library_path() -> Path:
    """The MuJoCo shared library inside the ``mujoco`` package (the bindings' own)."""
    folder = Path(mujoco.__file__).resolve().parent
    found = [
        p
        for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
        for p in sorted(folder.glob(pattern))
    ]
    if not found:
        raise RuntimeError(
            f"no MuJoCo shared library next to the mujoco {mujoco.__version__} bindings in "
            f"{folder}: the compiled state read needs libmujoco"
        )
    return found[0]


llvm.load_library_permanently(str(library_path()))

_ptr, _int = types.uint64, types.intc
# void mj_subtreeVel(const mjModel* m, mjData* d)
subtree_vel = types.ExternalFunction("mj_subtreeVel", types.void(_ptr, _ptr))
# void mj_objectVelocity(m, d, int objtype, int objid, mjtNum res[6], int flg_local)
object_velocity = types.ExternalFunction(
    "mj_objectVelocity", types.void(_ptr, _ptr, _int, _int, _ptr, _int)
)
# void mj_fullM(m, d, mjtNum* dst)
full_m = types.ExternalFunction("mj_fullM", types.void(_ptr, _ptr, _ptr))
# void mj_jac(m, d, mjtNum* jacp, mjtNum* jacr, const mjtNum point[3], int body), and mj_jacDot
jac = types.ExternalFunction("mj_jac", types.void(_ptr, _ptr, _ptr, _ptr, _ptr, _int))
jac_dot = types.ExternalFunction("mj_jacDot", types.void(_ptr, _ptr, _ptr, _ptr, _ptr, _int))


@intrinsic
def float_pointer(typingctx: Any, address: Any) -> Any:
    """The address (``uint64``) of a float64 buffer as a pointer, for ``numba.carray``.

    For a kernel that reads arrays it is handed as addresses: one integer array instead of
    many array arguments, each of which costs numba's dispatcher a type check per call. The
    caller keeps the arrays alive.
    """
    sig = types.CPointer(types.float64)(types.uint64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.inttoptr(args[0], context.get_value_type(signature.return_type))

    return sig, codegen
