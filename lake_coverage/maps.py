"""
Lake maps: Nav2 map-server files and the seed paper's 0/1 matrix <-> a LakeMap.

A LakeMap holds an occupancy grid with the values of ``nav_msgs/OccupancyGrid``: 0 is free,
100 occupied, -1 unknown, and 1..99 the scaled probabilities of Nav2's ``scale`` mode.  The grid
is indexed ``[y, x]`` with row 0 at the bottom of the map (OccupancyGrid order), so an image is
flipped when it is read.  A cell is water only when its occupancy is exactly 0: unknown cells and
cells that are merely likely free are never planned on.
"""

from dataclasses import dataclass
import math
from pathlib import Path

from lake_coverage.errors import MapLoadError
import numpy as np
from PIL import Image
import yaml

FREE = 0
OCCUPIED = 100
UNKNOWN = -1

MAP_MODES = ('trinary', 'scale', 'raw')

#: The largest map image load_map accepts by default, in cells (5000 x 5000); a parameter
#: (``max_map_cells`` of map_server, ``--max-map-cells`` of the CLI) raises it.
DEFAULT_MAX_MAP_CELLS = 25_000_000

# Our own size check, with the file's name in the message, replaces Pillow's global one.
Image.MAX_IMAGE_PIXELS = None

# The pixel values Nav2's map_saver writes in trinary mode.
SAVED_FREE_PIXEL = 254
SAVED_OCCUPIED_PIXEL = 0
SAVED_UNKNOWN_PIXEL = 205


@dataclass(frozen=True)
class LakeMap:
    """
    An occupancy grid with its placement in the map frame.

    :ivar occupancy: int8 array [height, width], OccupancyGrid values, row 0 at the bottom.
    :ivar resolution: edge length of one cell, metres.
    :ivar origin: (x, y, yaw) of the lower-left corner of cell (0, 0) in the map frame, metres and
        radians, as in a Nav2 map YAML.
    :ivar shore: None, or the surveyed open water the grid was rasterised from (a shapely
        Polygon or MultiPolygon in grid metres: (0, 0) is the lower-left corner of cell (0, 0)).
        With it, land is everything outside that polygon as well as every cell that is not
        water: the clearance holds from the real shoreline, not only from the cells' squares.
    """

    occupancy: np.ndarray
    resolution: float
    origin: tuple = (0.0, 0.0, 0.0)
    shore: object = None

    def __post_init__(self):
        occupancy = np.asarray(self.occupancy)
        if occupancy.ndim != 2 or occupancy.shape[0] == 0 or occupancy.shape[1] == 0:
            raise MapLoadError(
                f'a map needs a non-empty 2-D grid, got shape {tuple(occupancy.shape)}')
        if not (isinstance(self.resolution, (int, float)) and math.isfinite(self.resolution)
                and self.resolution > 0):
            raise MapLoadError(
                f'map resolution must be a positive number, got {self.resolution!r}')
        if len(self.origin) != 3 or not all(math.isfinite(float(v)) for v in self.origin):
            raise MapLoadError(f'map origin must be three finite numbers [x, y, yaw], '
                               f'got {self.origin!r}')
        object.__setattr__(self, 'occupancy', occupancy.astype(np.int8, copy=False))
        object.__setattr__(self, 'resolution', float(self.resolution))
        object.__setattr__(self, 'origin', tuple(float(v) for v in self.origin))

    @property
    def width(self):
        """Return the number of columns (cells along x)."""
        return self.occupancy.shape[1]

    @property
    def height(self):
        """Return the number of rows (cells along y)."""
        return self.occupancy.shape[0]

    @property
    def water(self):
        """Boolean grid [y, x]: True where the cell is free water."""
        return self.occupancy == FREE


def lake_map_from_matrix(matrix, resolution=1.0, origin=(0.0, 0.0, 0.0)):
    """
    Build a LakeMap from the paper's matrix form (0 = water, 1 = obstacle).

    The matrix is written as the paper prints it: its first row is the top of the map.  So the
    paper's cell (row r, column c) becomes grid cell (x = c, y = rows - 1 - r).
    """
    matrix = np.asarray(matrix)
    if matrix.ndim != 2 or not np.isin(matrix, (0, 1)).all():
        raise MapLoadError('a paper matrix must be a 2-D array of 0 (water) and 1 (obstacle)')
    occupancy = np.where(np.flipud(matrix) == 1, OCCUPIED, FREE).astype(np.int8)
    return LakeMap(occupancy, resolution, origin)


def lake_map_to_matrix(lake_map):
    """Return the paper's matrix form of a map: 0 = water, 1 = anything else, top row first."""
    return np.flipud(np.where(lake_map.water, 0, 1)).astype(np.int8)


def paper_cell_to_grid(row, column, height):
    """Convert the paper's (row, column) cell to grid (x, y) on a map of ``height`` rows."""
    return column, height - 1 - row


def grid_cell_to_paper(x, y, height):
    """Convert grid (x, y) to the paper's (row, column) on a map of ``height`` rows."""
    return height - 1 - y, x


def _read_yaml(yaml_path):
    if not yaml_path.exists():
        raise MapLoadError(f'{yaml_path}: map file does not exist')
    if not yaml_path.is_file():
        raise MapLoadError(f'{yaml_path}: is not a file')
    try:
        document = yaml.safe_load(yaml_path.read_text(encoding='utf-8'))
    except UnicodeDecodeError as error:
        raise MapLoadError(f'{yaml_path}: not a text file ({error.reason})') from None
    except OSError as error:
        raise MapLoadError(f'{yaml_path}: cannot read ({error.strerror})') from None
    except RecursionError:
        raise MapLoadError(f'{yaml_path}: malformed YAML: nested too deeply') from None
    except yaml.YAMLError as error:
        where = getattr(error, 'problem_mark', None)
        position = f' at line {where.line + 1}, column {where.column + 1}' if where else ''
        problem = getattr(error, 'problem', None) or str(error)
        raise MapLoadError(f'{yaml_path}: malformed YAML{position}: {problem}') from None
    if not isinstance(document, dict):
        raise MapLoadError(f'{yaml_path}: a map YAML must be a mapping of keys to values')
    return document


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _is_finite(value):
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _number(document, key, yaml_path):
    if key not in document:
        raise MapLoadError(f'{yaml_path}: required field {key!r} is missing')
    value = document[key]
    if not _is_number(value):
        raise MapLoadError(f'{yaml_path}: field {key!r} must be a number, got {value!r}')
    if not _is_finite(value):
        raise MapLoadError(f'{yaml_path}: field {key!r} must be finite, got {value!r}')
    return float(value)


def _load_parameters(document, yaml_path):
    if 'image' not in document:
        raise MapLoadError(f"{yaml_path}: required field 'image' is missing")
    image = document['image']
    if not isinstance(image, str) or not image or '\0' in image:
        raise MapLoadError(f"{yaml_path}: field 'image' must be a non-empty file name, "
                           f'got {image!r}')
    resolution = _number(document, 'resolution', yaml_path)
    if resolution <= 0:
        raise MapLoadError(f"{yaml_path}: field 'resolution' must be positive, got {resolution}")
    origin = document.get('origin')
    if 'origin' not in document:
        raise MapLoadError(f"{yaml_path}: required field 'origin' is missing")
    if (not isinstance(origin, list) or len(origin) != 3
            or not all(_is_number(v) and _is_finite(v) for v in origin)):
        raise MapLoadError(f"{yaml_path}: field 'origin' must be a list of three numbers "
                           f'[x, y, yaw], got {origin!r}')
    free_thresh = _number(document, 'free_thresh', yaml_path)
    occupied_thresh = _number(document, 'occupied_thresh', yaml_path)
    if not 0.0 <= free_thresh < occupied_thresh <= 1.0:
        raise MapLoadError(f'{yaml_path}: thresholds must satisfy 0 <= free_thresh < '
                           f'occupied_thresh <= 1, got free_thresh={free_thresh}, '
                           f'occupied_thresh={occupied_thresh}')
    mode = document.get('mode', 'trinary')
    if mode not in MAP_MODES:
        known_modes = ', '.join(MAP_MODES)
        raise MapLoadError(f"{yaml_path}: field 'mode' must be one of {known_modes}, "
                           f'got {mode!r}')
    if 'negate' not in document:
        raise MapLoadError(f"{yaml_path}: required field 'negate' is missing")
    negate = document['negate']
    if isinstance(negate, bool):
        negate = int(negate)
    if negate not in (0, 1):
        raise MapLoadError(f"{yaml_path}: field 'negate' must be 0 or 1 (or a boolean), "
                           f'got {negate!r}')
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = yaml_path.parent / image_path
    return image_path, resolution, tuple(float(v) for v in origin), free_thresh, \
        occupied_thresh, mode, bool(negate)


def _read_pixels(image_path, max_cells):
    """Return (shade of R, G, B in 0..1, alpha in 0..1 or None) as float arrays [row, column]."""
    if not image_path.exists():
        raise MapLoadError(f'{image_path}: map image does not exist')
    if not image_path.is_file():
        raise MapLoadError(f'{image_path}: map image is not a file')
    try:
        with Image.open(image_path) as image:
            width, height = image.size
            if width * height > max_cells:
                raise MapLoadError(
                    f'{image_path}: image is {width} x {height} = {width * height} cells, over '
                    f'the limit of {max_cells} cells (raise max_map_cells to load it)')
            if width == 0 or height == 0:
                raise MapLoadError(f'{image_path}: image has zero size ({width} x {height})')
            image.load()
            return _shade_and_alpha(image, image_path)
    except MapLoadError:
        raise
    except Exception as error:  # Pillow's decoders raise many kinds of error on corrupt files.
        raise MapLoadError(f'{image_path}: cannot read map image '
                           f'({type(error).__name__}: {error})') from None


def _shade_and_alpha(image, image_path):
    mode = image.mode
    if mode == 'P':
        image = image.convert('RGBA' if 'transparency' in image.info else 'RGB')
    elif mode == '1':
        image = image.convert('L')
    mode = image.mode
    if mode in ('I;16', 'I;16B', 'I;16L', 'I'):
        # Pillow opens 16-bit grey images as 'I;16' or 'I'; both hold 0..65535.
        pixels = np.asarray(image, dtype=np.float64)
        return np.clip(pixels / 65535.0, 0.0, 1.0), None
    if mode not in ('L', 'LA', 'RGB', 'RGBA'):
        raise MapLoadError(f'{image_path}: unsupported image mode {mode!r} '
                           f'(use 8- or 16-bit grey, RGB or RGBA)')
    pixels = np.asarray(image)
    if mode == 'L':
        return pixels / 255.0, None
    if mode == 'LA':
        return pixels[..., 0] / 255.0, pixels[..., 1] / 255.0
    # Sum the colour channels as integers: no float copy of every channel.
    shade = pixels[..., :3].sum(axis=2, dtype=np.uint16) / (3 * 255.0)
    return shade, (pixels[..., 3] / 255.0 if mode == 'RGBA' else None)


def occupancy_from_pixels(shade, alpha, mode, negate, free_thresh, occupied_thresh):
    """
    Turn image brightness into OccupancyGrid values exactly as Nav2's map_io does.

    :param shade: float array [image row, column], mean of the colour channels, 0 black .. 1 white.
    :param alpha: float array of the same shape (1 = opaque) or None for an image without alpha.
    :param mode: 'trinary', 'scale' or 'raw'.
    :param negate: when True, black is free and white occupied.
    :param free_thresh, occupied_thresh: the YAML thresholds, 0..1.
    :returns: int8 array [y, x] with row 0 at the bottom (the image's last row).
    """
    if mode == 'trinary' and alpha is not None:
        # Nav2 averages alpha in with the colour channels in trinary mode.
        shade = (shade * 3.0 + alpha) / 4.0
    occupied_probability = shade if negate else 1.0 - shade
    if mode == 'raw':
        value = np.round(shade * 255.0)
        cells = np.where(value <= OCCUPIED, value, UNKNOWN)
    else:
        cells = np.full(shade.shape, UNKNOWN, dtype=np.float64)
        cells[occupied_probability < free_thresh] = FREE
        cells[occupied_probability > occupied_thresh] = OCCUPIED
        if mode == 'scale':
            between = (occupied_probability >= free_thresh) & \
                (occupied_probability <= occupied_thresh)
            cells[between] = np.rint((occupied_probability[between] - free_thresh)
                                     / (occupied_thresh - free_thresh) * 100.0)
            if alpha is not None:
                cells[alpha < 1.0] = UNKNOWN
    return np.flipud(cells).astype(np.int8)


def load_map(yaml_path, max_cells=DEFAULT_MAX_MAP_CELLS):
    """
    Load a Nav2 map-server map (YAML plus PGM, PNG or another image Pillow reads).

    A map made by ``lake-coverage import`` comes back with its surveyed shoreline
    (``LakeMap.shore``), read from the files beside the YAML.

    :param max_cells: largest image (width * height) accepted; checked from the image header
        before any pixel is decoded, so a file claiming a huge size costs no memory.
    :raises MapLoadError: naming the file and what is wrong with it.
    """
    yaml_path = Path(yaml_path)
    document = _read_yaml(yaml_path)
    image_path, resolution, origin, free_thresh, occupied_thresh, mode, negate = \
        _load_parameters(document, yaml_path)
    shade, alpha = _read_pixels(image_path, max_cells)
    occupancy = occupancy_from_pixels(shade, alpha, mode, negate, free_thresh, occupied_thresh)
    lake_map = LakeMap(occupancy, resolution, origin)
    from lake_coverage.geo import attach_shore
    return attach_shore(lake_map, yaml_path)


def save_map(lake_map, yaml_path, image_format='pgm', free_thresh=0.196, occupied_thresh=0.65):
    """
    Save a map as Nav2's map_saver does in trinary mode: YAML beside a PGM or PNG image.

    Free cells (occupancy <= free_thresh * 100) become 254, occupied ones (>= occupied_thresh *
    100) 0, and everything else 205, so ``load_map`` gives back the same water and obstacles.
    The default free_thresh is 0.196, the ROS convention: with Nav2's 0.25 an unknown pixel
    (205, occupancy probability 0.196) would load back as free water.
    Returns the path of the image written.
    """
    if image_format not in ('pgm', 'png'):
        raise ValueError(f'image_format must be pgm or png, got {image_format!r}')
    yaml_path = Path(yaml_path)
    image_path = yaml_path.with_suffix('.' + image_format)
    occupancy = np.flipud(lake_map.occupancy).astype(np.int16)
    pixels = np.full(occupancy.shape, SAVED_UNKNOWN_PIXEL, dtype=np.uint8)
    known = (occupancy >= 0) & (occupancy <= OCCUPIED)
    pixels[known & (occupancy <= round(free_thresh * 100))] = SAVED_FREE_PIXEL
    pixels[known & (occupancy >= round(occupied_thresh * 100))] = SAVED_OCCUPIED_PIXEL
    Image.fromarray(pixels, mode='L').save(image_path)
    x, y, yaw = lake_map.origin
    document = {
        'image': image_path.name,
        'mode': 'trinary',
        'resolution': lake_map.resolution,
        'origin': [x, y, yaw],
        'negate': 0,
        'occupied_thresh': occupied_thresh,
        'free_thresh': free_thresh,
    }
    yaml_path.write_text(yaml.safe_dump(document, default_flow_style=None, sort_keys=False),
                         encoding='utf-8')
    return image_path
