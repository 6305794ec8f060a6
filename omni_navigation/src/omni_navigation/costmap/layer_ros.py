"""The ROS side of a costmap layer (costmap_2d's Layer::onInitialize / activate / deactivate).

A layer's registry entry (``costmap.layers``) names its ROS side; ``Costmap2DROS`` makes one
per layer that has it, with the layer and the costmap (its ``name``, ``lock``, ``params``,
``active`` flag, ``layered`` costmap, tf lookups ``lookup`` / ``lookup_transform`` and
``took_in_map``), and calls:

- ``on_initialize()`` once: subscribe what the layer reads;
- ``activate(now)`` when the costmap starts again after ``stop()`` (move_base's
  shutdown_costmaps);
- ``before_update()`` in each update cycle, under the costmap's lock, before the layers update;
- ``stale_sources(now)``: the names of its sources out of date (costmap_2d's isCurrent), each
  warned about.
"""
from __future__ import annotations


class LayerROS:
    def __init__(self, layer, costmap):
        self.layer, self.costmap = layer, costmap
        self.subs = []

    def on_initialize(self) -> None:
        """Subscribe the layer's topics."""

    def activate(self, now: float) -> None:
        """The costmap starts again at ``now`` [s] (sim time)."""

    def before_update(self) -> None:
        """An update cycle begins (the costmap's lock held)."""

    def stale_sources(self, now: float) -> list[str]:
        """The layer's sources silent for longer than they should be (warned)."""
        return []
