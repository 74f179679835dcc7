# Where labrador_lake.yaml lies on the Earth: map x = easting - 591170.0, map y = northing - 6298040.0 in EPSG:32620.
# Written by lake-coverage import; Nav2 never reads this file.
format: lake_coverage geo reference 1
crs: EPSG:32620
easting: 591170.0
northing: 6298040.0
latitude: 56.81726850945032
longitude: -61.50645128183389
map: labrador_lake.yaml
source: labrador_lake.geojson
shoreline: labrador_lake.shore.geojson
