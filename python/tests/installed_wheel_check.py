"""Run by scripts/wheel_test.sh from a directory outside the clone, with the wheel installed in a fresh venv and
REACTIVE_GRASP_LIBRARY unset: the wheel carries the library, the package loads it from beside itself, and it
works. Argument: the wheel file. Exits non-zero (an AssertionError) otherwise."""

import os
import sys
import zipfile
from pathlib import Path

wheel = Path(sys.argv[1])
assert "REACTIVE_GRASP_LIBRARY" not in os.environ
# A platform wheel (it holds a native library), for any Python 3 (ctypes: no CPython ABI).
tags = wheel.name[: -len(".whl")].split("-")[-3:]
assert tags[:2] == ["py3", "none"] and tags[2] != "any", f"wheel tags {tags}"
names = zipfile.ZipFile(wheel).namelist()
assert "reactive_grasp/libreactive_grasp.so" in names, f"no library in the wheel: {names}"
assert "reactive_grasp/_abi_generated.py" in names, f"no generated ctypes module in the wheel: {names}"

import numpy as np  # noqa: E402

import reactive_grasp as rg  # noqa: E402

package_dir = Path(rg.__file__).resolve().parent
assert Path.cwd().resolve() not in package_dir.parents, f"imported from the working directory: {package_dir}"
loaded = Path(rg.library()._name).resolve()
assert loaded == package_dir / "libreactive_grasp.so", f"loaded {loaded}, not the wheel's library"

model = rg.Model.panda()
q = model.q_ready()
fk = model.forward_kinematics(q)
assert fk.base_T_tool.shape == (4, 4) and np.isclose(np.linalg.det(fk.base_T_tool[:3, :3]), 1.0)
ctl = rg.Controller(model)
ctl.set_target(0.0, fk.position_m + [0.05, 0.0, 0.0], fk.quat_xyzw)
out = ctl.update(0.0, q, np.zeros(7))
assert out.phase == rg.Phase.APPROACHING, out.phase
print(f"wheel {wheel.name}: library {loaded}, ABI {rg.library().rg_abi_version()}, FK and a planner cycle work")
