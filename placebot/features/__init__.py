"""The paper's 120 placement features (section Features), vectorized over candidates.

``featurize(object_points, area_points, T_area_object)`` returns (N,120) float32. The points
are surface samples (``point_clouds``: 1000 on the object in its model frame, 5000 on the area
in its frame, uniform by area, seeded); everything is measured in the area frame, z up.

Index map:

=========  ===========================================================================
index      feature
=========  ===========================================================================
0, 1, 2    supporting contacts: min, max, variance of the k = 20 smallest vertical
           distances c_i from object points down to the area [m, m, m^2]
3-11       caging: height of the highest area point in each of the 9 columns (j, k)
           of the 3x3x3 zones, relative to the placing point [m]; index 3 + 3j + k
12-23      caging: side distances for layers i = 0 (bottom), 1, 2 (top): 12 + 4i + s,
           s = 0: -x (d_i1), 1: +x (d_i2), 2: -y (d_i3), 3: +y (d_i4) [m]
24-55      signatures: object points per region Omega_ab, index 24 + 8a + b
56-87      signatures: area points within 1.5 rho_max per region, index 56 + 8a + b
88-119     signatures: c_ab / t_ab per region, index 88 + 8a + b
=========  ===========================================================================

Choices the paper leaves open:

- **The placing point** p is the centre of the object's axis-aligned box at the placement
  (the point the candidate generator puts at the drawn location).
- **Vertical distance** c_i: from object point i down to the highest area point at most one
  grid cell (1 cm) away horizontally and not above it; where there is none, down to the
  area's lowest point. k = 20 (2 % of the object's points).
- **Caging zones**: the object's box in the area frame scaled by 1.6 about its centre, the
  middle third of each axis the box scaled by 1.05; i indexes z, j indexes x (0 is -x), k
  indexes y. Side distances follow the paper's formula over all object points, so
  d_i1 = (lowest x of the object) - (highest x of the area points in zones (i, 0, *)).
- **Angles**: inclination theta from +z, azimuth phi from +x counter-clockwise, both of the
  area frame; a = floor(theta / 45 deg), b = floor(phi / 45 deg); a point on a boundary goes
  to the higher bin.
- **Empty regions**: a count of no points is 0 (so the 32 object counts sum to the object's
  points); every other feature of an empty region (a column height, a side distance, a
  ratio) is -1, as in the paper.

Two implementations compute these definitions. ``tests/features_reference.py`` is the
straightforward one (every object point placed, every area point tested against every
candidate); ``featurize`` is the fast one (``compute``): the object's points once per distinct
rotation, the area's through an :class:`AreaIndex` (kd-tree walks for caging and signatures, a
bounded search for the contacts), each candidate's walks and searches in loops compiled with
numba (``@numba.njit(cache=True)``, no fastmath: the same IEEE operations in the same order as
the reference's numpy code). It returns the reference's numbers (the same counts and empty
regions, everything else within float32 rounding; in practice bit for bit), checked in
``tests/test_features.py``; the speed is in BENCHMARKS.md. The loops are compiled on first use
and cached next to the modules (``__pycache__``, or ``NUMBA_CACHE_DIR``).
"""

from placebot.features.area_index import AreaIndex
from placebot.features.compute import NUM_FEATURES, featurize, point_clouds
from placebot.features.config import FEATURE_VERSION, FeatureConfig

__all__ = ["FEATURE_VERSION", "NUM_FEATURES", "AreaIndex", "FeatureConfig", "featurize", "point_clouds"]
