"""
``make geo-bench``: import plus plan of a 10 km2 lake at 2 m (issue 12's speed and memory target).

The lake is the shipped Labrador lake scaled about its centroid to 10 km2 (geodesic), so it
keeps a real shoreline and its two islands.  ``lake-coverage import`` and ``lake-coverage plan``
run as a user runs them, each in its own process; the figures are their wall times and peak
resident memory (the process's own ru_maxrss), and what they print.
"""

import json
import os
from pathlib import Path
import re
import subprocess
import sys
import time

from lake_coverage import geo
import shapely
from shapely import affinity

REPOSITORY = Path(__file__).resolve().parents[1]
OUT = Path(os.environ.get('OUT', REPOSITORY / 'out')) / 'geo_bench'
COMMAND = str(Path(sys.executable).parent / 'lake-coverage')
AREA_M2 = 10e6
RESOLUTION_M = 2.0
TARGET_S, TARGET_GB = 20.0, 2.0


def scaled_lake(path):
    """Write the shipped lake scaled to AREA_M2 as GeoJSON; return its geodesic area."""
    shoreline = geo.read_shoreline(REPOSITORY / 'config' / 'lakes' / 'labrador_lake.geojson')
    scale = (AREA_M2 / geo.geodesic_area_m2(shoreline.water, shoreline.crs)) ** 0.5
    lake = affinity.scale(shoreline.water, scale, scale, origin=shoreline.water.centroid)
    path.write_text(json.dumps({'type': 'FeatureCollection', 'features': [{
        'type': 'Feature', 'properties': {'name': 'labrador_lake scaled to 10 km2'},
        'geometry': shapely.geometry.mapping(lake)}]}))
    return geo.geodesic_area_m2(lake, shoreline.crs)


def timed(*arguments):
    """Run one command; return (seconds, peak RSS in GB, stdout)."""
    began = time.perf_counter()
    process = subprocess.Popen([COMMAND, *map(str, arguments)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(process.pid, 0)
    seconds = time.perf_counter() - began
    output, errors = process.stdout.read(), process.stderr.read()
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        raise SystemExit(f'geo-bench: {" ".join(map(str, arguments))} failed:\n{errors}')
    return seconds, usage.ru_maxrss / 1024.0 ** 2, output


def line(output, label):
    """Return the value of one row of a table the CLI printed."""
    found = re.search(rf'^{re.escape(label)}\s{{2,}}(.*)$', output, re.MULTILINE)
    return found.group(1) if found else '?'


def main():
    """Print the figures and whether the target is met."""
    OUT.mkdir(parents=True, exist_ok=True)
    area = scaled_lake(OUT / 'lake10.geojson')
    import_s, import_gb, imported = timed('import', OUT / 'lake10.geojson', '--resolution',
                                          RESOLUTION_M, '-o', OUT / 'lake10.yaml')
    plan_s, plan_gb, planned = timed('plan', OUT / 'lake10.yaml')
    export_s, export_gb, exported = timed('plan', OUT / 'lake10.yaml', '--export',
                                          OUT / 'route.waypoints', '--export',
                                          OUT / 'route.geojson')
    total_s, peak_gb = import_s + plan_s, max(import_gb, plan_gb)
    met = total_s <= TARGET_S and peak_gb <= TARGET_GB
    print(f'lake: {area / 1e6:.3f} km2 geodesic at {RESOLUTION_M:g} m; '
          f'{line(imported, "grid")}')
    print(f'water area       {line(imported, "water area")}')
    print(f'import           {import_s:6.2f} s, peak {import_gb:.2f} GB')
    print(f'plan             {plan_s:6.2f} s, peak {plan_gb:.2f} GB '
          f'(planning {line(planned, "planning time")})')
    print(f'coverage         {line(planned, "coverage")}')
    print(f'swept coverage   {line(planned, "swept coverage")}')
    print(f'plan + export    {export_s:6.2f} s, peak {export_gb:.2f} GB (.waypoints and '
          f'.geojson): {export_s - plan_s:+.2f} s for the export')
    print(f'mission          {line(exported, "mission")}')
    print(f'import + plan    {total_s:6.2f} s, peak {peak_gb:.2f} GB: target {TARGET_S:g} s and '
          f'{TARGET_GB:g} GB {"met" if met else "MISSED"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
