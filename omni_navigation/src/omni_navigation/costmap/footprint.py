"""Robot footprints: polygons in the base frame and their radii (placed in the world by
:func:`omni_common.se2.transform_points`)."""
from __future__ import annotations

import ast

import numpy as np


def footprint_from_radius(radius: float, n: int = 16) -> np.ndarray:
    """A regular ``n``-gon of circumradius ``radius`` [m] (costmap_2d's makeFootprintFromRadius)."""
    a = np.arange(n) * 2.0 * np.pi / n
    return np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)


def parse_footprint(value) -> np.ndarray:
    """(n, 2) array from a footprint parameter: a list of [x, y] or its string form."""
    if isinstance(value, str):
        value = ast.literal_eval(value) if value.strip() else []
    pts = np.asarray(value, dtype=float)
    if pts.size == 0:
        return np.zeros((0, 2))
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3:
        raise ValueError(f"footprint must be a list of at least 3 [x, y] points, got {value!r}")
    return pts


def pad_footprint(pts: np.ndarray, padding: float) -> np.ndarray:
    """Move every point away from the axes by ``padding`` [m] (costmap_2d's padFootprint)."""
    return pts + np.sign(pts) * padding


def inscribed_radius(pts: np.ndarray) -> float:
    """Distance [m] from the origin to the nearest polygon edge."""
    a, b = pts, np.roll(pts, -1, axis=0)
    return float(np.min(point_segment_distance(np.zeros((1, 2)), a, b)))


def circumscribed_radius(pts: np.ndarray) -> float:
    """Distance [m] from the origin to the farthest vertex."""
    return float(np.max(np.hypot(pts[:, 0], pts[:, 1])))


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances between points p (m, 2) and segments a-b (k, 2) -> (m, k)."""
    ab = b - a
    ap = p[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(ap * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0.0, 1.0)
    d = ap - t[..., None] * ab[None]
    return np.hypot(d[..., 0], d[..., 1])


def perimeter_points(pts: np.ndarray, spacing: float) -> np.ndarray:
    """Points along the polygon edges (closed), at most ``spacing`` [m] apart, in the base frame."""
    out = []
    for a, b in zip(pts, np.roll(pts, -1, axis=0), strict=False):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing)))
        t = np.arange(n)[:, None] / n
        out.append(a + t * (b - a))
    return np.concatenate(out, axis=0)


def points_in_polygon(px: np.ndarray, py: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Mask of the points inside a polygon (even-odd rule)."""
    inside = np.zeros(np.shape(px), dtype=bool)
    for (x1, y1), (x2, y2) in zip(poly, np.roll(poly, -1, axis=0), strict=False):
        crosses = (y1 > py) != (y2 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = x1 + (py - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (px < xint)
    return inside
