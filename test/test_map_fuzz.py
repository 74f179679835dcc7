"""
Map loading under hostile input: specific bad files, and byte-level fuzzing (hypothesis).

Every case must end in one MapLoadError naming the file and the problem, or in a valid map;
never in another exception.
"""

import io
import os

from conftest import example_count, record_reliability
from hypothesis import given, HealthCheck, settings, strategies as st
from lake_coverage.errors import MapLoadError
from lake_coverage.maps import load_map
import numpy as np
from PIL import Image
import pytest

#: Mutated files for each seed file in the ``ci`` profile: 4 seeds make 2,400 files a run.
FUZZ_EXAMPLES = example_count(int(os.environ.get('LAKE_COVERAGE_FUZZ_EXAMPLES', '600')))

VALID_YAML = ('image: {image}\nmode: trinary\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\n'
              'negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n')


def pgm_bytes():
    pixels = np.full((6, 9), 254, dtype=np.uint8)
    pixels[2:4, 3:5] = 0
    buffer = io.BytesIO()
    Image.fromarray(pixels, mode='L').save(buffer, format='PPM')
    return buffer.getvalue()


def png_bytes(mode='L'):
    pixels = np.full((6, 9, 3) if mode == 'RGB' else (6, 9), 254, dtype=np.uint8)
    buffer = io.BytesIO()
    Image.fromarray(pixels, mode=mode).save(buffer, format='PNG')
    return buffer.getvalue()


def write_case(folder, image_name, image_data, yaml_text=None):
    (folder / image_name).write_bytes(image_data)
    yaml_path = folder / 'map.yaml'
    yaml_path.write_text(yaml_text if yaml_text is not None
                         else VALID_YAML.format(image=image_name))
    return yaml_path


def expect_error(yaml_path, *fragments, max_cells=None):
    with pytest.raises(MapLoadError) as raised:
        if max_cells:
            load_map(yaml_path, max_cells)
        else:
            load_map(yaml_path)
    message = str(raised.value)
    for fragment in fragments:
        assert fragment in message, message
    return message


IMAGE_CASES = [
    ('zero-byte PGM', 'm.pgm', b'', 'm.pgm: cannot read map image'),
    ('zero-byte PNG', 'm.png', b'', 'm.png: cannot read map image'),
    ('truncated PGM', 'm.pgm', pgm_bytes()[:30], 'm.pgm: cannot read map image'),
    ('truncated PNG', 'm.png', png_bytes()[:40], 'm.png: cannot read map image'),
    ('corrupt PNG', 'm.png', png_bytes()[:40] + b'\x00' * 40 + png_bytes()[80:],
     'm.png: cannot read map image'),
    ('wrong magic', 'm.pgm', b'P9\n9 6\n255\n' + b'\xfe' * 54, 'm.pgm: cannot read map image'),
    ('text as image', 'm.png', b'this is not an image at all', 'm.png: cannot read map image'),
    ('huge header', 'm.pgm', b'P5\n100000 100000\n255\n' + b'\x00' * 64,
     'image is 100000 x 100000 = 10000000000 cells, over the limit of 25000000 cells'),
]


@pytest.mark.parametrize('label, name, data, message', IMAGE_CASES,
                         ids=[case[0] for case in IMAGE_CASES])
def test_bad_images_give_one_specific_error(tmp_path, label, name, data, message):
    expect_error(write_case(tmp_path, name, data), message)
    record_reliability('map image: truncated, corrupt, zero-byte, wrong magic, huge header',
                       1, 'MapLoadError naming the image and the problem')


def test_size_limit_is_a_parameter(tmp_path):
    yaml_path = write_case(tmp_path, 'm.png', png_bytes())
    expect_error(yaml_path, 'image is 9 x 6 = 54 cells, over the limit of 50 cells',
                 max_cells=50)
    assert load_map(yaml_path, 54).occupancy.shape == (6, 9)
    record_reliability('map image: size over max_map_cells', 2,
                       'rejected before decoding; a raised limit loads it')


def test_sixteen_bit_and_colour_images_load(tmp_path):
    grey16 = Image.fromarray(np.full((4, 5), 65000, dtype=np.uint16))
    grey16.save(tmp_path / 'g16.png')
    (tmp_path / 'g16.yaml').write_text(VALID_YAML.format(image='g16.png'))
    assert (load_map(tmp_path / 'g16.yaml').occupancy == 0).all()
    (tmp_path / 'rgb.png').write_bytes(png_bytes('RGB'))
    (tmp_path / 'rgb.yaml').write_text(VALID_YAML.format(image='rgb.png'))
    assert (load_map(tmp_path / 'rgb.yaml').occupancy == 0).all()
    record_reliability('map image: 16-bit grey, colour', 2, 'loaded with Nav2 semantics')


YAML_CASES = [
    ('malformed', 'image: [m.png\n', 'malformed YAML'),
    ('not a mapping', '42\n', 'must be a mapping'),
    ('missing image', VALID_YAML.replace('image: {image}\n', ''), "'image' is missing"),
    ('missing resolution', VALID_YAML.replace('resolution: 0.5\n', ''),
     "'resolution' is missing"),
    ('wrong type', VALID_YAML.replace('resolution: 0.5', 'resolution: [0.5]'),
     "'resolution' must be a number"),
    ('negative resolution', VALID_YAML.replace('0.5', '-0.5'), "'resolution' must be positive"),
    ('zero resolution', VALID_YAML.replace('0.5', '0'), "'resolution' must be positive"),
    ('NaN resolution', VALID_YAML.replace('0.5', '.nan'), "'resolution' must be finite"),
    ('origin of two', VALID_YAML.replace('[0.0, 0.0, 0.0]', '[0.0, 0.0]'),
     "'origin' must be a list of three numbers"),
    ('origin of four', VALID_YAML.replace('[0.0, 0.0, 0.0]', '[0, 0, 0, 0]'),
     "'origin' must be a list of three numbers"),
    ('negate text', VALID_YAML.replace('negate: 0', 'negate: maybe'), "'negate' must be 0 or 1"),
    ('missing image file', VALID_YAML.replace('{image}', 'absent.png'),
     'absent.png: map image does not exist'),
    ('image is a folder', VALID_YAML.replace('{image}', 'folder'),
     'folder: map image is not a file'),
]


@pytest.mark.parametrize('label, text, message', YAML_CASES, ids=[c[0] for c in YAML_CASES])
def test_bad_yaml_gives_one_specific_error(tmp_path, label, text, message):
    (tmp_path / 'folder').mkdir()
    (tmp_path / 'm.png').write_bytes(png_bytes())
    yaml_path = tmp_path / 'map.yaml'
    yaml_path.write_text(text.replace('{image}', 'm.png'))
    expect_error(yaml_path, message)
    record_reliability('map YAML: malformed, missing or mistyped fields, bad resolution or '
                       'origin, image missing or a folder', 1,
                       'MapLoadError naming the file and the field')


def test_image_path_escaping_through_dotdot_is_allowed_as_in_nav2(tmp_path):
    (tmp_path / 'images').mkdir()
    (tmp_path / 'maps').mkdir()
    (tmp_path / 'images' / 'm.png').write_bytes(png_bytes())
    yaml_path = tmp_path / 'maps' / 'map.yaml'
    yaml_path.write_text(VALID_YAML.format(image='../images/m.png'))
    assert load_map(yaml_path).occupancy.shape == (6, 9)
    record_reliability('map YAML: image path escaping through ..', 1, 'loaded, as in Nav2')


def mutate(data, positions, values, cut):
    mutated = bytearray(data)
    for position, value in zip(positions, values):
        if mutated:
            mutated[position % len(mutated)] = value
    return bytes(mutated[:cut]) if cut is not None else bytes(mutated)


FUZZ_SETTINGS = settings(max_examples=FUZZ_EXAMPLES,
                         suppress_health_check=[HealthCheck.too_slow,
                                                HealthCheck.function_scoped_fixture])

SEEDS = {'pgm': pgm_bytes(), 'png': png_bytes(), 'rgb.png': png_bytes('RGB')}


@pytest.mark.parametrize('kind', sorted(SEEDS))
@FUZZ_SETTINGS
@given(positions=st.lists(st.integers(0, 10_000), max_size=8),
       values=st.lists(st.integers(0, 255), max_size=8),
       cut=st.one_of(st.none(), st.integers(0, 400)))
def test_fuzzed_images_never_escape_as_another_exception(tmp_path, kind, positions, values,
                                                         cut):
    name = 'm.' + kind.split('.')[-1]
    yaml_path = write_case(tmp_path, name, mutate(SEEDS[kind], positions, values, cut))
    try:
        load_map(yaml_path)
    except MapLoadError as error:
        assert name in str(error)
    record_reliability('fuzzed map image bytes (hypothesis)', 1,
                       'a valid map or one MapLoadError naming the file')


@FUZZ_SETTINGS
@given(positions=st.lists(st.integers(0, 10_000), max_size=6),
       values=st.lists(st.sampled_from(list(b' :[]{},-.0123456789abnx#\n\t\'"!&*|>')),
                       max_size=6),
       cut=st.one_of(st.none(), st.integers(0, 200)))
def test_fuzzed_yaml_never_escapes_as_another_exception(tmp_path, positions, values, cut):
    (tmp_path / 'm.png').write_bytes(SEEDS['png'])
    text = mutate(VALID_YAML.format(image='m.png').encode(), positions, values, cut)
    yaml_path = tmp_path / 'map.yaml'
    yaml_path.write_bytes(text)
    try:
        load_map(yaml_path)
    except MapLoadError as error:
        # It names the YAML or the image the (mutated) YAML points to, both in this folder.
        assert str(error).startswith(str(tmp_path)), error
    record_reliability('fuzzed map YAML text (hypothesis)', 1,
                       'a valid map or one MapLoadError naming the file')
