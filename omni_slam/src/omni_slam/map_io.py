"""Map files in map_server's format: a PGM (or any image Pillow reads) plus a YAML description.

Grids here are as in nav_msgs/OccupancyGrid: int8 (height, width), row 0 at the map origin (the
image's bottom row), -1 unknown, 0 free, 100 occupied (1..99 in ``scale`` mode, 0..255 in ``raw``
mode, kept in an int16 grid). Loading applies map_server's rules: the pixel's channel mean ``c``
(alpha excluded outside trinary mode), ``c = 255 - c`` if negate, ``p = (255 - c) / 255``;
``p > occupied_thresh`` -> 100, ``p < free_thresh`` -> 0, else -1 (trinary, or a transparent pixel)
or ``1 + 98 (p - free) / (occ - free)`` (scale); raw stores ``c``. Saving applies map_saver's:
``0 <= v <= free`` -> 254, ``v >= occ`` -> 0, else 205 (free 25, occ 65 by default), and writes
``occupied_thresh: 0.65``, ``free_thresh: 0.196`` and ``negate: 0`` as map_saver does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

MODES = ("trinary", "scale", "raw")


class MapFileError(Exception):
    """A map file that is missing or malformed; the message names the file."""


@dataclass(frozen=True)
class MapFile:
    """A loaded map: the grid and the YAML's fields."""

    data: np.ndarray            # (height, width), OccupancyGrid order and values
    resolution: float           # [m/cell]
    origin: tuple               # (x [m], y [m], yaw [rad]) of cell (0, 0)'s lower-left corner
    negate: bool = False
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196
    mode: str = "trinary"
    image: str = ""

    @property
    def width(self) -> int:
        return int(self.data.shape[1])

    @property
    def height(self) -> int:
        return int(self.data.shape[0])


def load_map(yaml_path) -> MapFile:
    """Read a map_server YAML file and its image; MapFileError names the file on any problem."""
    yaml_path = Path(yaml_path)
    desc = _read_yaml(yaml_path)
    res = _number(desc, "resolution", yaml_path)
    if res <= 0:
        raise MapFileError(f"{yaml_path}: resolution must be > 0, got {res}")
    origin = desc.get("origin")
    if (not isinstance(origin, (list, tuple)) or len(origin) != 3
            or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in origin)):
        raise MapFileError(f"{yaml_path}: origin must be a list [x, y, yaw], got {origin!r}")
    negate = _number(desc, "negate", yaml_path)
    occ = _number(desc, "occupied_thresh", yaml_path)
    free = _number(desc, "free_thresh", yaml_path)
    mode = desc.get("mode", "trinary")
    if mode not in MODES:
        raise MapFileError(f"{yaml_path}: mode must be one of {MODES}, got {mode!r}")
    image = desc.get("image")
    if not isinstance(image, str) or not image:
        raise MapFileError(f"{yaml_path}: missing image tag")
    image_path = Path(image) if Path(image).is_absolute() else yaml_path.parent / image
    pixels, alpha = _read_image(image_path, mode)
    data = pixels_to_grid(pixels, alpha, bool(negate), occ, free, mode)
    return MapFile(data, float(res), tuple(float(v) for v in origin), bool(negate), float(occ),
                   float(free), mode, str(image_path))


def _read_yaml(path: Path) -> dict:
    try:
        text = path.read_text()
    except OSError as e:
        raise MapFileError(f"{path}: cannot read map file: {e.strerror}") from e
    try:
        desc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise MapFileError(f"{path}: not valid YAML: {e}") from e
    if not isinstance(desc, dict):
        raise MapFileError(f"{path}: not a map description (a YAML mapping)")
    return desc


def _number(desc: dict, key: str, path: Path) -> float:
    v = desc.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise MapFileError(f"{path}: the map does not contain a valid {key} tag (got {v!r})")
    return float(v)


def _read_image(path: Path, mode: str):
    """Channel mean (h, w) float, top row first, and alpha (h, w) or None."""
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(path) as img:
            img.load()
            bands = img.getbands()
            arr = np.asarray(img.convert("RGBA" if "A" in bands else
                                         ("L" if len(bands) == 1 else "RGB")), dtype=np.float64)
    except FileNotFoundError as e:
        raise MapFileError(f"{path}: map image not found") from e
    except (OSError, UnidentifiedImageError, ValueError) as e:
        raise MapFileError(f"{path}: cannot read map image: {e}") from e
    if arr.ndim == 2:
        return arr, None
    if arr.shape[2] == 4:
        alpha = arr[..., 3]
        color = arr if mode == "trinary" else arr[..., :3]
        return color.mean(axis=2), alpha
    return arr.mean(axis=2), None


def pixels_to_grid(pixels: np.ndarray, alpha, negate: bool, occupied_thresh: float,
                   free_thresh: float, mode: str = "trinary") -> np.ndarray:
    """map_server's pixel rule on channel means ``pixels`` (top row first) -> grid (bottom
    row first)."""
    c = 255.0 - pixels if negate else pixels
    if mode == "raw":
        return np.flipud(np.floor(c)).astype(np.int16)
    p = (255.0 - c) / 255.0
    out = np.full(c.shape, -1, dtype=np.int8)
    if mode == "scale":
        between = (p <= occupied_thresh) & (p >= free_thresh)
        if alpha is not None:
            between &= alpha >= 1.0
        ratio = (p[between] - free_thresh) / (occupied_thresh - free_thresh)
        out[between] = (1.0 + 98.0 * ratio).astype(np.int8)
    out[p > occupied_thresh] = 100
    out[p < free_thresh] = 0
    return np.flipud(out)


def grid_to_pixels(data: np.ndarray, occ: int = 65, free: int = 25) -> np.ndarray:
    """map_saver's rule: grid (bottom first) -> uint8 image (top first), 254 / 0 / 205."""
    data = np.asarray(data)
    img = np.full(data.shape, 205, dtype=np.uint8)
    img[data >= occ] = 0
    img[(data >= 0) & (data <= free)] = 254
    return np.flipud(img)


def save_map(stem, data: np.ndarray, resolution: float, origin, occ: int = 65,
             free: int = 25) -> tuple[Path, Path]:
    """Write ``stem.pgm`` and ``stem.yaml`` as map_saver does; returns both paths."""
    stem = Path(stem)
    if stem.suffix in (".pgm", ".yaml"):
        stem = stem.with_suffix("")
    stem.parent.mkdir(parents=True, exist_ok=True)
    pgm, yml = stem.with_suffix(".pgm"), stem.with_suffix(".yaml")
    img = grid_to_pixels(data, occ, free)
    header = f"P5\n# CREATOR: omni_slam map_saver {resolution:.3f} m/pix\n"
    header += f"{img.shape[1]} {img.shape[0]}\n255\n"
    try:
        pgm.write_bytes(header.encode("ascii") + img.tobytes())
        yml.write_text(f"image: {pgm.name}\nresolution: {resolution:f}\n"
                       f"origin: [{origin[0]:f}, {origin[1]:f}, {origin[2]:f}]\n"
                       "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n")
    except OSError as e:
        raise MapFileError(f"{stem}: cannot write map: {e.strerror}") from e
    return pgm, yml


def save_png(path, data: np.ndarray) -> Path:
    """A picture of a grid (bottom first): white free, black occupied, grey unknown."""
    from PIL import Image
    path = Path(path)
    Image.fromarray(grid_to_pixels(data, occ=50, free=49)).save(path)
    return path


def save_trajectory_png(path, data: np.ndarray, resolution: float, origin,
                        xy: np.ndarray) -> Path:
    """The grid as :func:`save_png` draws it, with the path through ``xy`` (M, 2) [m] in red."""
    from PIL import Image, ImageDraw
    path = Path(path)
    gray = grid_to_pixels(data, occ=50, free=49)
    img = Image.fromarray(np.stack([gray] * 3, axis=-1))
    cols = (np.asarray(xy)[:, 0] - origin[0]) / resolution
    rows = gray.shape[0] - (np.asarray(xy)[:, 1] - origin[1]) / resolution
    ImageDraw.Draw(img).line(list(zip(cols.tolist(), rows.tolist(), strict=True)),
                             fill=(220, 0, 0), width=1)
    img.save(path)
    return path

