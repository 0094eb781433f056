from glob import glob

from setuptools import find_packages, setup

package_name = "scara_cpa_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    package_data={"scara_cpa_ros.paper": ["*.csv"], "scara_cpa_ros.config": ["*.yaml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/msg_docs", glob("msg_docs/*.md")),
        ("share/" + package_name + "/config", glob("scara_cpa_ros/config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="scara_cpa_ros developers",
    maintainer_email="dev@scara-cpa-ros.invalid",
    description="SCARA geometric calibration by joint invariants and Circle Point Analysis",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "scara-cpa = scara_cpa_ros.cli.main:run",
            "scara_sim = scara_cpa_ros.nodes.scara_sim:main",
            "tracker_sim = scara_cpa_ros.nodes.tracker_sim:main",
            "leica_tracker = scara_cpa_ros.nodes.leica_tracker:main",
            "emscon_sim = scara_cpa_ros.nodes.emscon_sim:main",
            "sequencer = scara_cpa_ros.nodes.sequencer:main",
            "recorder = scara_cpa_ros.nodes.recorder:main",
            "identification = scara_cpa_ros.nodes.identification:main",
            "player = scara_cpa_ros.nodes.player:main",
            "compensator = scara_cpa_ros.nodes.compensator:main",
            "verifier = scara_cpa_ros.nodes.verifier:main",
        ],
    },
)
