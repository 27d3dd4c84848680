"""Builds and loads the model library the emulator serves over LoadModelLibrary (model_library/fcimodels.c,
the 30 functions of libfranka's libfcimodels.h). The emulator uses the same library for the transforms it
reports (O_T_EE, O_T_EE_d, O_T_EE_c), so the state and libfranka's Model agree."""

import ctypes
import os
import subprocess
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).resolve().parent / "model_library" / "fcimodels.c"


def build(out_dir):
    """Compiles fcimodels.c into out_dir/libfcimodels.so (again only when the source is newer)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lib = out_dir / "libfcimodels.so"
    if lib.exists() and lib.stat().st_mtime >= SOURCE.stat().st_mtime:
        return lib
    cc = os.environ.get("CC", "cc")
    tmp = out_dir / f"libfcimodels.so.{os.getpid()}"
    subprocess.run(
        [cc, "-O2", "-std=c11", "-D_DEFAULT_SOURCE", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC",
         "-fvisibility=hidden", str(SOURCE), "-o", str(tmp), "-lm"],
        check=True,
    )
    tmp.replace(lib)
    return lib


_D = ctypes.POINTER(ctypes.c_double)


def _ptr(a):
    return a.ctypes.data_as(_D)


class Model:
    """The served library through ctypes: column-major outputs reshaped as libfranka's Model returns them."""

    def __init__(self, path):
        self.path = Path(path)
        self.lib = ctypes.CDLL(str(path))
        for name in ("M_NE", "c_NE", "g_NE"):
            getattr(self.lib, name).restype = None
        self.lib.M_NE.argtypes = [_D, _D, ctypes.c_double, _D, _D]
        self.lib.c_NE.argtypes = [_D, _D, _D, ctypes.c_double, _D, _D]
        self.lib.g_NE.argtypes = [_D, _D, ctypes.c_double, _D, _D]
        self._out16 = np.zeros(16)
        self._zero3 = np.zeros(3)
        self._zero9 = np.zeros(9)

    def pose(self, frame, q, F_T_EE=None):
        """O_T_J<frame> (1..9) as a 4x4 matrix."""
        q = np.ascontiguousarray(q, dtype=float)
        out = np.zeros(16)
        fn = getattr(self.lib, f"O_T_J{frame}")
        if frame == 9:
            fn(_ptr(q), _ptr(np.ascontiguousarray(F_T_EE, dtype=float).reshape(16, order="F")), _ptr(out))
        else:
            fn(_ptr(q), _ptr(out))
        return out.reshape(4, 4, order="F")

    def pose_colmajor_into(self, q, F_T_EE_colmajor, out16):
        """O_T_EE straight into a column-major 16-array (the state's layout), no allocation."""
        self.lib.O_T_J9(_ptr(q), _ptr(F_T_EE_colmajor), _ptr(out16))

    def jacobian(self, frame, q, F_T_EE=None, body=False):
        """The 6x7 Jacobian of frame 1..9 (rows v, omega), in the base frame or (body) in the frame itself."""
        out = np.zeros(42)
        fn = getattr(self.lib, f"{'Ji' if body else 'O'}_J_J{frame}")
        if frame == 1:
            fn(_ptr(out))
        else:
            q = np.ascontiguousarray(q, dtype=float)
            if frame == 9:
                fn(_ptr(q), _ptr(np.ascontiguousarray(F_T_EE, dtype=float).reshape(16, order="F")), _ptr(out))
            else:
                fn(_ptr(q), _ptr(out))
        return out.reshape(6, 7, order="F")

    def mass(self, q, m_load=0.0, F_x_Cload=None, I_load=None):
        out = np.zeros(49)
        self.lib.M_NE(_ptr(np.ascontiguousarray(q, dtype=float)), _ptr(self._i(I_load)), m_load,
                      _ptr(self._c(F_x_Cload)), _ptr(out))
        return out.reshape(7, 7, order="F")

    def coriolis(self, q, dq, m_load=0.0, F_x_Cload=None, I_load=None):
        out = np.zeros(7)
        self.lib.c_NE(_ptr(np.ascontiguousarray(q, dtype=float)), _ptr(np.ascontiguousarray(dq, dtype=float)),
                      _ptr(self._i(I_load)), m_load, _ptr(self._c(F_x_Cload)), _ptr(out))
        return out

    def gravity(self, q, g_earth=(0.0, 0.0, -9.81), m_load=0.0, F_x_Cload=None):
        out = np.zeros(7)
        self.lib.g_NE(_ptr(np.ascontiguousarray(q, dtype=float)), _ptr(np.ascontiguousarray(g_earth, dtype=float)),
                      m_load, _ptr(self._c(F_x_Cload)), _ptr(out))
        return out

    def _c(self, v):
        return self._zero3 if v is None else np.ascontiguousarray(v, dtype=float)

    def _i(self, v):
        return self._zero9 if v is None else np.ascontiguousarray(v, dtype=float).reshape(9, order="F")
