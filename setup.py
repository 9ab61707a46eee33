"""ament_python package shoe_floor_ros (installable with pip or colcon)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "shoe_floor_ros"
NODES = [
    "ft_driver",
    "psecr_reader",
    "pressure_estimator",
    "slip_predictor",
    "rcof_monitor",
    "camera_source",
    "contour_extractor",
    "alert_listener",
]

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml") + glob("config/*.xml") + glob("config/*.json")),
        (f"share/{PACKAGE}/config/scenes", glob("config/scenes/*.yaml")),
        # the example bags (shoe_floor_ros.resources.bags_dir): analyze / bench work installed
        *[(f"share/{PACKAGE}/{d}", sorted(glob(f"{d}/*"))) for d in sorted(glob("bags/*"))],
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="shoe_floor_ros developers",
    maintainer_email="shoe-floor@example.com",
    description="Real-time ROS 2 node graph for an instrumented smart shoe (slip-and-fall research).",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": ["shoe-floor = shoe_floor_ros.cli.main:main"]
        + [f"{n} = shoe_floor_ros.nodes.{n}:main" for n in NODES],
    },
)
