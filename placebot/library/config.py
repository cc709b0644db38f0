"""The ``[library]`` section: where the library is and what a mesh must be to enter it."""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, model_validator

from placebot.shapes.library_shape import default_library_dir


class LibraryConfig(BaseModel):
    """Settings of the object and area library (``[library]`` in the TOML file)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    dir: Path | None = Field(
        default=None,
        description="the library folder; empty: $PLACEBOT_LIBRARY_DIR, else $XDG_DATA_HOME/placebot/library, "
        "else ~/.local/share/placebot/library",
    )
    max_file_mb: float = Field(default=256.0, gt=0, description="largest mesh file accepted [MB]")
    max_triangles: int = Field(default=2_000_000, ge=4, description="most triangles a mesh may have")
    min_extent_m: float = Field(
        default=0.01, gt=0, description="an object's or area's largest extent is at least this [m]"
    )
    max_object_extent_m: float = Field(default=1.0, gt=0, description="an object's largest extent is at most this [m]")
    max_area_extent_m: float = Field(default=3.0, gt=0, description="an area's largest extent is at most this [m]")
    min_thickness_m: float = Field(default=0.0012, gt=0, description="thinnest extent along an axis [m] (simulation)")
    min_mass_kg: float = Field(default=0.001, gt=0, description="lightest object accepted [kg]")
    max_mass_kg: float = Field(default=5.0, gt=0, description="heaviest object accepted [kg] (the arm's payload)")
    default_density_kg_m3: float = Field(
        default=1000.0, gt=0, description="density when neither mass nor density is given"
    )
    decompose_max_triangles: int = Field(
        default=2000, ge=100, description="a mesh with more triangles is simplified (quadric decimation) before CoACD"
    )
    coacd_threshold: float = Field(default=0.05, gt=0, le=1, description="CoACD concavity threshold")
    coacd_seed: int = Field(default=0, ge=0, description="CoACD's seed")
    coacd_mcts_iterations: int = Field(
        default=30, ge=1, description="CoACD's tree-search iterations (its default: 150)"
    )
    coacd_mcts_nodes: int = Field(default=10, ge=1, description="CoACD's tree-search nodes (its default: 20)")
    coacd_resolution: int = Field(default=500, ge=100, description="CoACD's sampling resolution (its default: 2000)")
    coacd_max_convex_hull: int = Field(default=32, ge=-1, description="most convex parts (-1: no limit)")
    points_seed: int = Field(default=0, ge=0, description="seed of the stored surface points")
    grasp_seed: int = Field(default=0, ge=0, description="seed of the grasp sampling")
    preview_px: int = Field(default=480, ge=64, le=4096, description="preview picture's width and height [px]")

    @model_validator(mode="after")
    def _ordered(self) -> LibraryConfig:
        if self.min_extent_m >= min(self.max_object_extent_m, self.max_area_extent_m):
            raise ValueError("min_extent_m must be below max_object_extent_m and max_area_extent_m")
        if self.min_mass_kg >= self.max_mass_kg:
            raise ValueError("min_mass_kg must be below max_mass_kg")
        return self

    @property
    def path(self) -> Path:
        """The library folder in use."""
        return Path(self.dir).expanduser() if self.dir else default_library_dir()

    def coacd_settings(self) -> dict:
        """The keyword arguments given to ``coacd.run_coacd`` (recorded with every entry)."""
        return {
            "threshold": self.coacd_threshold,
            "seed": self.coacd_seed,
            "mcts_iterations": self.coacd_mcts_iterations,
            "mcts_nodes": self.coacd_mcts_nodes,
            "resolution": self.coacd_resolution,
            "max_convex_hull": self.coacd_max_convex_hull,
        }
