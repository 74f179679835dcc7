"""Install lake_coverage as an ament_python package."""

from pathlib import Path

from setuptools import find_packages, setup

PACKAGE_NAME = 'lake_coverage'


def config_data_files():
    """List every file under config/ for share/lake_coverage/, keeping its sub-folder."""
    entries = {}
    for path in sorted(Path('config').rglob('*')):
        if path.is_file():
            target = str(Path('share') / PACKAGE_NAME / path.parent)
            entries.setdefault(target, []).append(str(path))
    return sorted(entries.items())


setup(
    name=PACKAGE_NAME,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE_NAME]),
        ('share/' + PACKAGE_NAME, ['package.xml']),
    ] + config_data_files(),
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='lake_coverage maintainers',
    maintainer_email='maintainers@lake-coverage.invalid',
    description='Full-coverage route planning and simulation for lake-cleaning boats.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'lake-coverage = lake_coverage.cli:main',
            'map_server = lake_coverage.nodes.map_server:main',
            'planner = lake_coverage.nodes.planner:main',
            'boat = lake_coverage.nodes.boat:main',
            'foxglove = lake_coverage.nodes.foxglove:main',
        ],
    },
)
