"""Builds a wheel that carries the C ABI library: `pip install ./python` (or `pip wheel ./python`) runs
`cargo build --release -p <CARGO_PACKAGE> --lib` in the repository and copies the library into the package,
next to `__init__.py`, where the loader looks first (after REACTIVE_GRASP_LIBRARY). The wheel is tagged for
this platform (py3-none-<platform>: ctypes, no CPython extension). Environment: RG_WHEEL_LIBRARY, a library
already built, copied instead of running cargo; CARGO, CARGO_TARGET_DIR as for cargo."""

import os
import shutil
import subprocess
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

try:
    from setuptools.command.bdist_wheel import bdist_wheel
except ImportError:  # setuptools < 70.1
    from wheel.bdist_wheel import bdist_wheel

# The cargo package whose cdylib is the C ABI, and the file cargo makes of it.
CARGO_PACKAGE = "reactive_grasp_c"
LIBRARY_FILE = "libreactive_grasp.so"

WORKSPACE = Path(__file__).resolve().parent.parent


def built_library():
    """The library to ship: RG_WHEEL_LIBRARY, or the one cargo builds in the workspace's target directory."""
    prebuilt = os.environ.get("RG_WHEEL_LIBRARY")
    if prebuilt:
        path = Path(prebuilt)
        if not path.is_file():
            raise RuntimeError(f"RG_WHEEL_LIBRARY={prebuilt} is not a file")
        return path
    if not (WORKSPACE / "Cargo.toml").is_file():
        raise RuntimeError(
            f"no cargo workspace at {WORKSPACE}: build the wheel from the repository's python/ directory, "
            "or set RG_WHEEL_LIBRARY to a built library"
        )
    target = Path(os.environ.get("CARGO_TARGET_DIR", WORKSPACE / "target")).resolve()
    command = [os.environ.get("CARGO", "cargo"), "build", "--release", "--locked", "-p", CARGO_PACKAGE, "--lib"]
    print(" ".join(command), f"(CARGO_TARGET_DIR={target})", flush=True)
    subprocess.run(command, cwd=WORKSPACE, env={**os.environ, "CARGO_TARGET_DIR": str(target)}, check=True)
    return target / "release" / LIBRARY_FILE


class BuildPyWithLibrary(build_py):
    """build_py, then the library into the built package (never into the source tree)."""

    def run(self):
        super().run()
        if self.editable_mode:  # an editable install finds the workspace's target/release itself
            return
        package_dir = Path(self.build_lib) / "reactive_grasp"
        package_dir.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built_library(), package_dir / LIBRARY_FILE)


class NativeDistribution(Distribution):
    """Holds a native library: installed in platlib, a platform wheel."""

    def has_ext_modules(self):
        return True


class PlatformWheel(bdist_wheel):
    """A platform wheel for any Python 3 (ctypes, no Python ABI)."""

    def get_tag(self):
        _, _, platform = super().get_tag()
        return "py3", "none", platform


setup(distclass=NativeDistribution, cmdclass={"build_py": BuildPyWithLibrary, "bdist_wheel": PlatformWheel})
