"""The seeded lake generator and the packaged demo lake it made."""

from conftest import REPOSITORY
from lake_coverage.maps import load_map
from lake_coverage.preparation import reachable_from
from lake_coverage.synthetic import DEMO_LAKE, generate_lake, generate_rough_lake, walled_lake
import numpy as np
from scipy import ndimage


def test_the_packaged_demo_lake_is_the_generator_output():
    packaged = load_map(REPOSITORY / 'config' / 'maps' / 'demo_lake.yaml')
    generated = generate_lake(**DEMO_LAKE)
    assert np.array_equal(packaged.occupancy, generated.occupancy)
    assert packaged.resolution == DEMO_LAKE['resolution']


def test_demo_lake_is_a_realistic_shape():
    lake = generate_lake(**DEMO_LAKE)
    water = lake.water
    assert lake.width >= 200 and lake.height >= 200
    # Islands: land bodies not touching the map border.
    land_labels, land_count = ndimage.label(~water)
    border = set(np.unique(np.concatenate([land_labels[0], land_labels[-1],
                                           land_labels[:, 0], land_labels[:, -1]])))
    assert land_count - len(border - {0}) >= DEMO_LAKE['islands']
    # One body of water, and not a rectangle: many rows have a different extent.
    start = tuple(np.argwhere(water)[0][::-1])
    assert reachable_from(water, start).sum() == water.sum()
    extents = {int(row.sum()) for row in water if row.any()}
    assert len(extents) > 50


def test_same_seed_same_lake_other_seed_other_lake():
    first = generate_lake(80, 60, seed=3)
    assert np.array_equal(first.occupancy, generate_lake(80, 60, seed=3).occupancy)
    assert not np.array_equal(first.occupancy, generate_lake(80, 60, seed=4).occupancy)


def test_rough_lakes_are_a_pure_function_of_their_arguments():
    first = generate_rough_lake(120, 90, seed=5, islands=3, rocks=4, arms=1, channels=2)
    again = generate_rough_lake(120, 90, seed=5, islands=3, rocks=4, arms=1, channels=2)
    other = generate_rough_lake(120, 90, seed=6, islands=3, rocks=4, arms=1, channels=2)
    assert np.array_equal(first.occupancy, again.occupancy)
    assert not np.array_equal(first.occupancy, other.occupancy)


def test_rough_lakes_have_a_land_border_islands_and_rocks():
    lake = generate_rough_lake(200, 200, seed=9, islands=4, rocks=6)
    water = lake.water
    assert not (water[0].any() or water[-1].any() or water[:, 0].any() or water[:, -1].any())
    land_labels, land_count = ndimage.label(~water, structure=np.ones((3, 3)))
    sizes = np.bincount(land_labels.ravel())[1:]
    border = set(np.unique(np.concatenate([land_labels[0], land_labels[-1],
                                           land_labels[:, 0], land_labels[:, -1]])))
    enclosed = [size for label, size in enumerate(sizes, 1) if label not in border]
    # The four islands asked for, ringed by water; rocks of a few cells beside them (placed
    # where open water allows, so up to the six asked for).
    assert sum(size > 12 for size in enclosed) == 4
    assert 1 <= sum(size <= 12 for size in enclosed) <= 6


def test_rough_lake_features_add_water_beyond_the_plain_lake():
    plain = generate_rough_lake(160, 160, seed=2, islands=0)
    with_arms = generate_rough_lake(160, 160, seed=2, islands=0, arms=2, channels=2)
    assert with_arms.water.sum() > plain.water.sum()


def test_a_walled_lake_is_its_water_inside_a_wall_one_cell_thick_with_its_rocks():
    lake = walled_lake(4, 3, rocks=[(0, 0), (3, 2)])
    assert lake.resolution == 1.0
    # Row 0 of the grid is the bottom: the rock (0, 0) is the lake's lower left cell.
    assert lake.water.astype(int).tolist() == [
        [0, 0, 0, 0, 0, 0],
        [0, 0, 1, 1, 1, 0],
        [0, 1, 1, 1, 1, 0],
        [0, 1, 1, 1, 0, 0],
        [0, 0, 0, 0, 0, 0],
    ]
