# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Packaging for sun_sensor_ros (ament_python)."""

from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'sun_sensor_ros'

# What only the tools import (calibration, gap diagnosis, the bag tool, fleet jobs, plots and
# progress bars); a node needs none of it (test/nodes/test_node_imports.py), so a node-only
# install leaves them out and ``pip install sun_sensor_ros[tools]`` adds them. The pins are
# requirements.txt's (test/test_setup.py keeps them equal).
TOOLS_REQUIRE = [
    'scipy>=1.11,<2',
    'rosbags>=0.10,<0.12',
    'matplotlib>=3.8,<4',
    'tqdm>=4.66,<5',
    'distributed>=2024.8,<2027',
]

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'bench']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        (os.path.join('share', package_name, 'config'), glob('config/*.yaml')),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.launch.py')),
        (os.path.join('share', package_name, 'rosdep'), glob('rosdep/*.yaml')),
    ],
    install_requires=['setuptools'],
    extras_require={'tools': TOOLS_REQUIRE},
    zip_safe=True,
    maintainer='sun_sensor_ros maintainers',
    maintainer_email='maintainers@sun-sensor-ros.org',
    description='Sun-sensor decoding, simulation, calibration and gap diagnosis for ROS 2.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            # Any registered kind: sun_sensor_node <kind>; under a node's name, that kind.
            'sun_sensor_node = sun_sensor_ros.nodes.executables:sun_sensor_node',
            'quadrant_sun_sensor = sun_sensor_ros.nodes.executables:sun_sensor_node',
            'array_sun_sensor = sun_sensor_ros.nodes.executables:sun_sensor_node',
            'psd_sun_sensor = sun_sensor_ros.nodes.executables:sun_sensor_node',
            'css_sun_sensor = sun_sensor_ros.nodes.executables:sun_sensor_node',
            'sun_sensor_sim = sun_sensor_ros.nodes.executables:sun_sensor_sim',
            'sun_sensor_fusion = sun_sensor_ros.nodes.executables:sun_sensor_fusion',
            'sun_sensor_demo = sun_sensor_ros.cli.demo:main',
            'sun_sensor_simulate = sun_sensor_ros.cli.simulate:main',
            'sun_sensor_calibrate = sun_sensor_ros.cli.calibrate:main',
            'sun_sensor_gap = sun_sensor_ros.cli.gap:main',
            'sun_sensor_bag = sun_sensor_ros.cli.bag:main',
        ],
    },
)
