"""pip installation of the pure-Python libraries and the ``gearbox`` command (no ROS needed).

The ROS package (interfaces, ``ros2 run`` executables) is built by colcon from package.xml and
CMakeLists.txt; this file serves people who want the model and the diagnostics offline, in a
notebook: ``pip install .`` gives ``gearbox_sim``, ``gearbox_diagnostics`` and the ``gearbox``
command, with the default config and the kernel's C source under ``share/gearbox`` (the kernel
is compiled on first use with the system C compiler).
"""

from glob import glob

from setuptools import find_packages, setup

setup(
    name="gearbox-sim",
    version="0.1.0",
    description="Gearbox vibration simulator and condition-monitoring toolkit",
    license="Apache-2.0",
    python_requires="==3.11.*",
    packages=find_packages(include=("gearbox_sim", "gearbox_sim.*", "gearbox_diagnostics",
                                    "gearbox_diagnostics.*")),
    data_files=[
        ("share/gearbox/config", glob("config/*.yaml")),
        ("share/gearbox/src", glob("src/*.c") + glob("src/*.h")),
        ("share/gearbox/msg", glob("msg/*.msg")),
    ],
    install_requires=["numpy", "scipy", "PyYAML", "mcap", "zstandard", "matplotlib"],
    entry_points={"console_scripts": ["gearbox = gearbox_sim.app.gearbox:main"]},
)
