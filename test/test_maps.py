"""Map loading and saving with Nav2 map_server semantics, and the paper's matrix form."""

from lake_coverage.errors import MapLoadError
from lake_coverage.maps import (
    grid_cell_to_paper, lake_map_from_matrix, lake_map_to_matrix, LakeMap, load_map,
    occupancy_from_pixels, paper_cell_to_grid, save_map)
import numpy as np
from PIL import Image
import pytest

MAP_YAML = """image: {image}
mode: {mode}
resolution: 0.5
origin: [-1.0, 2.0, 0.0]
negate: {negate}
occupied_thresh: 0.65
free_thresh: 0.25
"""


def write_map(folder, pixels, mode='trinary', negate=0, image_name='map.png', image_mode='L'):
    Image.fromarray(np.asarray(pixels, dtype=np.uint8), mode=image_mode).save(
        folder / image_name)
    yaml_path = folder / 'map.yaml'
    yaml_path.write_text(MAP_YAML.format(image=image_name, mode=mode, negate=negate))
    return yaml_path


def test_paper_lake_matches_the_paper_matrix(paper_lake, paper_data):
    assert paper_lake.width == 8 and paper_lake.height == 5
    assert paper_lake.resolution == 1.0
    assert lake_map_to_matrix(paper_lake).tolist() == paper_data['grid']
    # The paper's cell (0, 3) is an obstacle and is grid cell (3, 4): the top row.
    assert paper_lake.occupancy[4, 3] == 100
    assert paper_lake.water.sum() == 33


def test_image_rows_are_flipped_so_row_zero_is_the_bottom(tmp_path):
    pixels = [[0, 254, 254],      # top image row: one obstacle at the left
              [254, 254, 254]]
    lake_map = load_map(write_map(tmp_path, pixels))
    assert lake_map.occupancy.tolist() == [[0, 0, 0], [100, 0, 0]]
    assert lake_map.origin == (-1.0, 2.0, 0.0)
    assert lake_map.resolution == 0.5


def test_trinary_thresholds_match_nav2():
    # occ = 1 - shade; occ > 0.65 occupied, occ < 0.25 free, else unknown.
    shade = np.array([[1.0, 0.76, 0.75, 0.5, 0.35, 0.34, 0.0]])
    cells = occupancy_from_pixels(shade, None, 'trinary', False, 0.25, 0.65)
    assert cells.tolist() == [[0, 0, -1, -1, -1, 100, 100]]


def test_negate_swaps_black_and_white():
    shade = np.array([[1.0, 0.0]])
    cells = occupancy_from_pixels(shade, None, 'trinary', True, 0.25, 0.65)
    assert cells.tolist() == [[100, 0]]


def test_scale_mode_maps_the_band_between_thresholds_to_percent():
    shade = np.array([[1.0, 0.55, 0.45, 0.0]])     # occ 0.0, 0.45, 0.55, 1.0
    cells = occupancy_from_pixels(shade, None, 'scale', False, 0.25, 0.65)
    assert cells.tolist() == [[0, 50, 75, 100]]


def test_scale_mode_makes_transparent_pixels_unknown():
    shade = np.array([[1.0, 1.0]])
    alpha = np.array([[1.0, 0.5]])
    cells = occupancy_from_pixels(shade, alpha, 'scale', False, 0.25, 0.65)
    assert cells.tolist() == [[0, -1]]


def test_trinary_mode_averages_alpha_with_the_colour():
    # White but fully transparent: shade (1 + 1 + 1 + 0) / 4 = 0.75, occ 0.25, not free.
    shade = np.array([[1.0, 1.0]])
    alpha = np.array([[1.0, 0.0]])
    cells = occupancy_from_pixels(shade, alpha, 'trinary', False, 0.25, 0.65)
    assert cells.tolist() == [[0, -1]]


def test_raw_mode_keeps_pixel_values_up_to_100():
    shade = np.array([[0.0, 50 / 255, 100 / 255, 101 / 255, 1.0]])
    cells = occupancy_from_pixels(shade, None, 'raw', False, 0.25, 0.65)
    assert cells.tolist() == [[0, 50, 100, -1, -1]]


def test_rgb_image_uses_the_mean_of_its_channels(tmp_path):
    pixels = np.zeros((1, 2, 3), dtype=np.uint8)
    pixels[0, 0] = (255, 255, 255)
    pixels[0, 1] = (255, 0, 0)       # mean 85 -> shade 0.333, occ 0.667 -> occupied
    lake_map = load_map(write_map(tmp_path, pixels, image_mode='RGB'))
    assert lake_map.occupancy.tolist() == [[0, 100]]


def test_save_then_load_gives_back_the_same_map(tmp_path):
    occupancy = np.array([[0, 100, -1], [0, 0, 100]], dtype=np.int8)
    original = LakeMap(occupancy, 0.2, (1.5, -2.0, 0.25))
    for image_format in ('pgm', 'png'):
        image_path = save_map(original, tmp_path / f'saved_{image_format}.yaml', image_format)
        assert image_path.suffix == '.' + image_format
        loaded = load_map(tmp_path / f'saved_{image_format}.yaml')
        assert loaded.occupancy.tolist() == occupancy.tolist()
        assert loaded.resolution == 0.2
        assert loaded.origin == (1.5, -2.0, 0.25)


def test_saved_pixels_are_map_saver_values(tmp_path):
    occupancy = np.array([[0, 100, -1, 50]], dtype=np.int8)
    image_path = save_map(LakeMap(occupancy, 1.0), tmp_path / 'm.yaml')
    assert np.asarray(Image.open(image_path)).tolist() == [[254, 0, 205, 205]]


def test_matrix_round_trip():
    matrix = [[0, 1, 0], [0, 0, 1]]
    lake_map = lake_map_from_matrix(matrix)
    assert lake_map.occupancy.tolist() == [[0, 0, 100], [0, 100, 0]]
    assert lake_map_to_matrix(lake_map).tolist() == matrix


def test_unknown_cells_are_not_water():
    lake_map = LakeMap(np.array([[0, -1, 100, 30]]), 1.0)
    assert lake_map.water.tolist() == [[True, False, False, False]]


@pytest.mark.parametrize('text, message', [
    ('image: [unclosed', 'malformed YAML at line 1'),
    ('- just\n- a list\n', 'must be a mapping'),
    ('resolution: 1.0\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n'
     'free_thresh: 0.25\n', "required field 'image' is missing"),
    ('image: m.png\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n',
     "required field 'resolution' is missing"),
    ('image: m.png\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n'
     'free_thresh: 0.25\n', "'resolution' must be positive"),
    ('image: m.png\nresolution: one\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n'
     'free_thresh: 0.25\n', "'resolution' must be a number"),
    ('image: m.png\nresolution: 1\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.65\n'
     'free_thresh: 0.25\n', "'origin' must be a list of three numbers"),
    ('image: m.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.2\n'
     'free_thresh: 0.25\n', 'thresholds must satisfy'),
    ('image: m.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n'
     'free_thresh: 0.25\nmode: fancy\n', "'mode' must be one of"),
    ('image: m.png\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n'
     'free_thresh: 0.25\n', "required field 'negate' is missing"),
    ('image: m.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n'
     'free_thresh: 0.25\n', 'map image does not exist'),
])
def test_bad_yaml_gives_one_specific_error(tmp_path, text, message):
    yaml_path = tmp_path / 'bad.yaml'
    yaml_path.write_text(text)
    with pytest.raises(MapLoadError) as raised:
        load_map(yaml_path)
    assert message in str(raised.value)
    assert str(tmp_path) in str(raised.value)


def test_missing_yaml_is_named(tmp_path):
    with pytest.raises(MapLoadError, match='map file does not exist'):
        load_map(tmp_path / 'absent.yaml')


def test_corrupt_image_is_named(tmp_path):
    (tmp_path / 'm.png').write_bytes(b'\x89PNG\r\n\x1a\n not really a png')
    (tmp_path / 'map.yaml').write_text(MAP_YAML.format(image='m.png', mode='trinary', negate=0))
    with pytest.raises(MapLoadError, match=r'm\.png: cannot read map image'):
        load_map(tmp_path / 'map.yaml')


def test_paper_cells_and_grid_cells_convert_both_ways():
    assert paper_cell_to_grid(0, 0, 5) == (0, 4)
    assert paper_cell_to_grid(2, 3, 5) == (3, 2)
    assert grid_cell_to_paper(3, 2, 5) == (2, 3)
    assert grid_cell_to_paper(*paper_cell_to_grid(4, 7, 5), 5) == (4, 7)
