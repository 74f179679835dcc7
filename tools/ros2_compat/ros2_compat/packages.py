"""Find packages and their executables as ros2run does, plus pip console scripts."""

from importlib import metadata
import os
from pathlib import Path
import sys
import sysconfig


def prefixes():
    """Return the install prefixes of AMENT_PREFIX_PATH, in order."""
    return [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]


def package_prefix(package):
    """Return the first prefix whose ament index lists ``package``, or None."""
    for prefix in prefixes():
        if (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / package).is_file():
            return prefix
    return None


def _is_executable(path):
    return path.is_file() and os.access(path, os.X_OK)


def console_scripts(package):
    """Return {name: path} of the console scripts a pip-installed ``package`` provides."""
    try:
        distribution = metadata.distribution(package)
    except metadata.PackageNotFoundError:
        return {}
    scripts_folder = Path(sysconfig.get_path('scripts'))
    found = {}
    for entry_point in distribution.entry_points:
        if entry_point.group == 'console_scripts':
            path = scripts_folder / entry_point.name
            if _is_executable(path):
                found[entry_point.name] = path
    return found


def executables(package):
    """
    Return {name: path} of a package's executables, or None if the package is not found.

    Like ros2run: the files in ``lib/PACKAGE`` of the package's prefix; for a package
    installed with pip (console scripts in ``bin/``), those console scripts.
    """
    prefix = package_prefix(package)
    found = {}
    if prefix is not None:
        folder = prefix / 'lib' / package
        if folder.is_dir():
            found = {path.name: path for path in sorted(folder.iterdir()) if _is_executable(path)}
    if not found:
        found = console_scripts(package)
    if prefix is None and not found:
        return None
    return found


def default_prefix():
    """Return the prefix of this Python environment (where the ROS 2 wheels put share/)."""
    return sys.prefix
