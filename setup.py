"""`pip install .`: the Python module mgtcal, built by the project's CMake (python/CMakeLists.txt).

Offline with Debian's packages (scripts/setup.sh installs them); the command, from the checkout:
    /usr/bin/python3 -m pip install --no-build-isolation --break-system-packages .
CMake builds in a folder of its own under setuptools' build folder, or in $MGTCAL_BUILD_DIR (an
existing build tree, scripts/build.sh's build/ say, to reuse its compiled libraries). The wheel
holds the package, the extension module and the WMM2025 coefficients the module reads.
"""
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.environ.get("MGTCAL_BUILD_DIR") or os.path.abspath(os.path.join(self.build_temp, "cmake"))
        fresh_tree_options = [] if os.environ.get("MGTCAL_BUILD_DIR") else [
            "-DCMAKE_BUILD_TYPE=Release", "-DMGTCAL_BUILD_TESTS=OFF", "-DMGTCAL_BUILD_BENCH=OFF"]
        subprocess.check_call(["cmake", "-S", ROOT, "-B", build, f"-DPython_EXECUTABLE={sys.executable}",
                               "-DMGTCAL_BUILD_PYTHON=ON"] + fresh_tree_options)
        subprocess.check_call(["cmake", "--build", build, "--target", "mgtcal_python", "-j", str(os.cpu_count() or 1)])
        target = self.get_ext_fullpath(ext.name)
        package = os.path.dirname(target)
        os.makedirs(os.path.join(package, "data"), exist_ok=True)
        shutil.copy2(os.path.join(build, "python", "mgtcal", os.path.basename(target)), target)
        shutil.copy2(os.path.join(ROOT, "sim", "data", "WMM2025.COF"), os.path.join(package, "data"))


setup(
    name="mgtcal",
    version="0.1.0",
    description="Calibration of magnetic gradient tensor systems: estimators, simulation, Monte-Carlo runner",
    packages=["mgtcal"],
    package_dir={"mgtcal": "python/mgtcal"},
    ext_modules=[Extension("mgtcal._mgtcal", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
    zip_safe=False,
)
