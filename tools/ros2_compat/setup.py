"""A small ``ros2`` command for ROS 2 installs from PyPI wheels, which have no ros2cli."""

from setuptools import setup

setup(
    name='ros2_compat',
    version='0.1.0',
    packages=['ros2_compat'],
    description='ros2 run / topic list|echo|hz / node list / pkg executables without ros2cli',
    license='Apache-2.0',
    entry_points={'console_scripts': ['ros2 = ros2_compat.cli:main']},
)
