"""
Synthetic lakes from fixed seeds: irregular shorelines, islands, inlets and channels.

Everything is vectorised over the grid; the same seed always gives the same lake.
"""

from lake_coverage.maps import FREE, LakeMap, OCCUPIED
import numpy as np


def _shoreline_radius(angles, generator, roughness, harmonics):
    """Radius factor (around 1) of a star-shaped shoreline at each angle, random harmonics."""
    radius = np.ones_like(angles)
    for order in range(2, harmonics + 2):
        amplitude = roughness * generator.uniform(0.3, 1.0) / order ** 0.9
        radius += amplitude * np.cos(order * angles + generator.uniform(0, 2 * np.pi))
    return radius


def generate_lake(width, height, seed, islands=6, inlets=1, roughness=0.35, harmonics=12,
                  resolution=1.0):
    """
    Return a LakeMap of a lake with a ragged shore, ``islands`` islands and ``inlets`` inlets.

    :param width, height: grid size in cells.
    :param seed: seed of the random generator; the lake is a pure function of the arguments.
    :param roughness: amplitude of the shoreline's wiggles, relative to the lake's radius.
    :param resolution: metres per cell of the returned map.
    """
    generator = np.random.default_rng(seed)
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    centre_x, centre_y = (width - 1) / 2.0, (height - 1) / 2.0
    semi_x, semi_y = 0.40 * width, 0.40 * height
    normalised_x, normalised_y = (xs - centre_x) / semi_x, (ys - centre_y) / semi_y
    distance = np.hypot(normalised_x, normalised_y)
    angles = np.arctan2(normalised_y, normalised_x)
    water = distance < _shoreline_radius(angles, generator, roughness, harmonics)

    for _ in range(inlets):
        # An inlet: a winding arm from inside the lake out towards the map edge.
        angle = generator.uniform(0, 2 * np.pi)
        steps = np.linspace(0.3, 1.2, 200)
        wobble = 0.25 * np.sin(steps * generator.uniform(4, 8) + generator.uniform(0, 6))
        arm_x = centre_x + steps * semi_x * np.cos(angle + wobble)
        arm_y = centre_y + steps * semi_y * np.sin(angle + wobble)
        half_width = generator.uniform(0.012, 0.025) * min(width, height) + 1.0
        for x, y in zip(arm_x, arm_y):
            water |= np.hypot(xs - x, ys - y) < half_width

    placed = 0
    for _ in range(islands * 20):
        if placed == islands:
            break
        x = generator.uniform(0.15, 0.85) * width
        y = generator.uniform(0.15, 0.85) * height
        radius = generator.uniform(0.02, 0.07) * min(width, height) + 1.0
        island_angles = np.arctan2(ys - y, xs - x)
        island = np.hypot(xs - x, ys - y) < radius * _shoreline_radius(
            island_angles, generator, 0.3, 5)
        # Keep islands inside the lake with open water around them.
        if water[island].all():
            water &= ~island
            placed += 1

    occupancy = np.where(water, FREE, OCCUPIED).astype(np.int8)
    return LakeMap(occupancy, resolution, (0.0, 0.0, 0.0))


#: The packaged demo lake, ``config/maps/demo_lake.yaml``, is this call, saved with save_map.
DEMO_LAKE = {'width': 320, 'height': 220, 'seed': 7, 'islands': 7, 'inlets': 2,
             'resolution': 2.0}
