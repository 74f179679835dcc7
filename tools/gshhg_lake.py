"""
Cut one lake with its islands out of GSHHG and write it as GeoJSON (how the shipped lake was made).

GSHHG ships with GMT as binned netCDF; ``gmt coast`` dumps its shorelines, lakes (level 2)
and islands in lakes (level 3), as pieces cut at bin edges.  This joins the pieces back into
rings and writes the lake that holds the given point as one Polygon with its islands as holes.

    apt-get install gmt gmt-gshhg-full
    gmt coast -R-61.55/-61.38/56.80/56.87 -Df -W -M -A0/2/3 > lake.txt
    python tools/gshhg_lake.py lake.txt -61.478 56.8335 config/lakes/labrador_lake.geojson
"""

import argparse
import json

import shapely
from shapely.geometry import mapping
from shapely.ops import linemerge, polygonize


def pieces_by_level(path):
    """Return {level: [LineString]} of a ``gmt coast -M`` dump."""
    pieces, level, points = {}, None, []

    def close_piece():
        if level is not None and len(points) > 1:
            pieces.setdefault(level, []).append(shapely.LineString(points))

    with open(path, encoding='utf-8') as dump:
        for line in dump:
            if line.startswith('>'):
                close_piece()
                level, points = int(line.rsplit('Level', 1)[1]), []
            elif line.strip():
                x, y = (float(value) for value in line.split()[:2])
                points.append((x, y))
    close_piece()
    return pieces


def main():
    """Write the lake around (LON, LAT) with its islands."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('dump')
    parser.add_argument('lon', type=float)
    parser.add_argument('lat', type=float)
    parser.add_argument('out')
    arguments = parser.parse_args()
    pieces = pieces_by_level(arguments.dump)
    point = shapely.Point(arguments.lon, arguments.lat)
    lakes = [lake for lake in polygonize(linemerge(pieces[2])) if lake.contains(point)]
    if len(lakes) != 1:
        raise SystemExit(f'{len(lakes)} lakes hold ({arguments.lon}, {arguments.lat})')
    lake = lakes[0]
    islands = [island for island in polygonize(linemerge(pieces.get(3, [])))
               if lake.contains(island)]
    polygon = shapely.Polygon(lake.exterior.coords, [i.exterior.coords for i in islands])
    assert polygon.is_valid, shapely.is_valid_reason(polygon)
    document = {'type': 'FeatureCollection', 'features': [{
        'type': 'Feature',
        'properties': {'name': 'labrador_lake',
                       'source': 'GSHHG 2.3.7 full resolution, level 2 (lake) and 3 (islands)',
                       'licence': 'LGPL-3.0-or-later', 'attribution': 'Wessel and Smith, GSHHG'},
        'geometry': mapping(polygon)}]}
    with open(arguments.out, 'w', encoding='utf-8') as out:
        json.dump(document, out, indent=1)
        out.write('\n')


if __name__ == '__main__':
    main()
