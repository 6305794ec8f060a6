"""A rectangle room with a pillar, ray-cast for the omni_slam unit tests (helper, not a test)."""
import numpy as np

ROOM = (-2.0, -1.5, 4.0, 2.5)        # xmin, ymin, xmax, ymax of the wall faces [m]
PILLAR = (1.0, 0.5, 1.4, 0.9)        # a box inside the room [m]


def _box_hits(x, y, c, s, box):
    """Smallest positive distance along (c, s) from (x, y) to a side of an axis-aligned box."""
    xmin, ymin, xmax, ymax = box
    best = np.full(np.shape(c), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for t, along, lo, hi in (((xmin - x) / c, y + (xmin - x) / c * s, ymin, ymax),
                                 ((xmax - x) / c, y + (xmax - x) / c * s, ymin, ymax),
                                 ((ymin - y) / s, x + (ymin - y) / s * c, xmin, xmax),
                                 ((ymax - y) / s, x + (ymax - y) / s * c, xmin, xmax)):
            ok = np.isfinite(t) & (t > 1e-9) & (along >= lo) & (along <= hi)
            best = np.where(ok, np.minimum(best, t), best)
    return best


def ray_cast(pose, angles, noise=0.0, rng=None, max_range=np.inf):
    """Ranges [m] from laser pose (x, y, theta) along ``angles`` to the room walls or pillar."""
    x, y, th = pose
    a = th + np.asarray(angles)
    c, s = np.cos(a), np.sin(a)
    r = np.minimum(_box_hits(x, y, c, s, ROOM), _box_hits(x, y, c, s, PILLAR))
    if noise:
        r = r + rng.normal(0.0, noise, r.shape)
    r[r > max_range] = np.inf
    return r


def wall_distance(x, y):
    """Distance [m] from points to the nearest surface of the room or pillar."""
    def box_surface(box):
        xmin, ymin, xmax, ymax = box
        dx = np.maximum(np.maximum(xmin - x, x - xmax), 0.0)
        dy = np.maximum(np.maximum(ymin - y, y - ymax), 0.0)
        outside = np.hypot(dx, dy)
        inside = np.minimum(np.minimum(x - xmin, xmax - x), np.minimum(y - ymin, ymax - y))
        return np.where(outside > 0, outside, inside)
    return np.minimum(box_surface(ROOM), box_surface(PILLAR))
