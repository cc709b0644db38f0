"""Everything about a placing area's points that the features search, built once per area."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebot.features.below import BelowIndex
from placebot.features.below_table import BelowTable
from placebot.features.range_max import RangeMax2D
from placebot.features.tree import PointTree

CAGE_LEAF = 16
"""Area points per leaf of the caging's kd-tree: smaller leaves look at fewer points one by one,
at the cost of more nodes to classify."""
SIGNATURE_LEAF = 64
"""Area points per leaf of the signatures' kd-tree (whose points are binned in vectorized loops,
so that larger leaves pay)."""


@dataclass(frozen=True)
class AreaIndex:
    """The area's points (P,3) [m] with their search structures: the below-search of the
    contacts, the highest point below each grid cell (for bounds), and two kd-trees (caging,
    and the signatures). Pass it to :func:`placebot.features.featurize` to reuse it across calls."""

    points: np.ndarray  # (P,3) [m], as given
    below: BelowIndex
    table: BelowTable  # the same searches, mostly by look-up
    top: RangeMax2D  # over below.cell_top(): the highest point the below-search can find
    tree: PointTree  # of the caging
    signature_tree: PointTree  # of the environment's signature

    @staticmethod
    def build(area_points: np.ndarray, cell_m: float) -> AreaIndex:
        """For area points (P,3) [m] and the horizontal grid ``cell_m`` [m] of the contacts."""
        pts = np.array(area_points, dtype=np.float64)
        below = BelowIndex.build(pts, cell_m)
        return AreaIndex(
            pts,
            below,
            BelowTable.build(below),
            RangeMax2D.build(below.cell_top(), below.z_min),
            PointTree.build(pts, CAGE_LEAF, sort_forms=False),
            PointTree.build(pts, SIGNATURE_LEAF, sort_forms=False),
        )
