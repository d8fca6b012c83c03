"""Builds the extension oe3d._oe3d with the project's own CMake build (target oe3d_python).

pip runs this through setuptools (pyproject.toml). The C++ library is compiled from the
repository around this folder, in setuptools' build folder. CMAKE_ARGS (space-separated) adds
CMake options, e.g. CMAKE_ARGS="-DOE3D_NATIVE=ON" for this processor only; OE3D_BUILD_JOBS sets
the parallel jobs (default: every core).
"""

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


class CMakeExtension(Extension):
    """An extension CMake builds: no sources for setuptools to compile."""

    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """Configures the project with OE3D_BUILD_PYTHON and builds only the module's target."""

    def build_extension(self, ext):
        if not (ROOT / "CMakeLists.txt").is_file():
            raise RuntimeError(f"oe3d: the C++ sources are not beside {HERE} (expected {ROOT})")
        output = Path(self.get_ext_fullpath(ext.name)).resolve()
        build = Path(self.build_temp).resolve() / "cmake"
        build.mkdir(parents=True, exist_ok=True)
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build),
            "-DCMAKE_BUILD_TYPE=Release",
            "-DOE3D_BUILD_PYTHON=ON",
            "-DOE3D_BUILD_TESTS=OFF",
            "-DOE3D_BUILD_BENCHMARKS=OFF",
            "-DOE3D_WERROR=OFF",
            f"-DPython3_EXECUTABLE={sys.executable}",
            f"-DOE3D_PYTHON_OUTPUT_DIR={output.parent}",
        ]
        if shutil.which("ninja"):
            configure += ["-G", "Ninja"]
        if shutil.which("ccache"):
            configure += ["-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"]
        configure += shlex.split(os.environ.get("CMAKE_ARGS", ""))
        jobs = os.environ.get("OE3D_BUILD_JOBS", str(os.cpu_count() or 1))
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "oe3d_python",
                        "--parallel", jobs], check=True)
        if not output.is_file():
            raise RuntimeError(f"oe3d: the build did not make {output}")


setup(ext_modules=[CMakeExtension("oe3d._oe3d")], cmdclass={"build_ext": CMakeBuild})
