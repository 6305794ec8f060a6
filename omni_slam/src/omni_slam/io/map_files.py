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

import contextlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from omni_common.grid import GridGeometry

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

    @property
    def geometry(self) -> GridGeometry:
        """Where the cells lie in the map frame (the origin's yaw not applied, as map_server)."""
        return GridGeometry(self.origin[0], self.origin[1], self.resolution, self.width,
                            self.height)


def load_map(yaml_path) -> MapFile:
    """Read a map_server YAML file and its image; MapFileError names the file on any problem."""
    yaml_path = Path(yaml_path)
    desc = _read_yaml(yaml_path)
    res = _number(desc, "resolution", yaml_path)
    if res <= 0:
        raise MapFileError(f"{yaml_path}: resolution must be > 0, got {res}")
    origin = desc.get("origin")
    if (not isinstance(origin, (list, tuple)) or len(origin) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                       and math.isfinite(v) for v in origin)):
        raise MapFileError(f"{yaml_path}: origin must be a list [x, y, yaw], got {origin!r}")
    negate = _number(desc, "negate", yaml_path)
    if negate not in (0.0, 1.0):
        raise MapFileError(f"{yaml_path}: negate must be 0 or 1, got {desc['negate']!r}")
    occ = _number(desc, "occupied_thresh", yaml_path)
    free = _number(desc, "free_thresh", yaml_path)
    if not 0.0 <= free < occ <= 1.0:
        raise MapFileError(f"{yaml_path}: thresholds must satisfy 0 <= free_thresh < "
                           f"occupied_thresh <= 1, got free_thresh {free:g}, "
                           f"occupied_thresh {occ:g}")
    mode = desc.get("mode", "trinary")
    if mode not in MODES:
        raise MapFileError(f"{yaml_path}: mode must be one of {MODES}, got {mode!r}")
    image = desc.get("image")
    if not isinstance(image, str) or not image.strip():
        raise MapFileError(f"{yaml_path}: the map does not contain a valid image tag "
                           f"(a file name; got {image!r})")
    image_path = Path(image) if Path(image).is_absolute() else yaml_path.parent / image
    pixels, alpha = _read_image(image_path, mode)
    data = pixels_to_grid(pixels, alpha, bool(negate), occ, free, mode)
    return MapFile(data, float(res), tuple(float(v) for v in origin), bool(negate), float(occ),
                   float(free), mode, str(image_path))


def _read_yaml(path: Path) -> dict:
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise MapFileError(f"{path}: cannot read map file: {e.strerror}") from e
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise MapFileError(f"{path}: not a map description (not UTF-8 text: byte "
                           f"{e.start})") from e
    try:
        desc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise MapFileError(f"{path}: not valid YAML{where}: {problem}") from e
    if not isinstance(desc, dict):
        raise MapFileError(f"{path}: not a map description (a YAML mapping)")
    return desc


def _number(desc: dict, key: str, path: Path) -> float:
    v = desc.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise MapFileError(f"{path}: the map does not contain a valid {key} tag (got {v!r})")
    return float(v)


MAX_CELLS = 50_000_000   # a map image larger than this (350 m x 350 m at 5 cm) is refused


def _read_image(path: Path, mode: str):
    """Channel mean (h, w) float, top row first, and alpha (h, w) or None."""
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(path) as img:
            if img.width * img.height > MAX_CELLS or img.width == 0 or img.height == 0:
                raise MapFileError(f"{path}: map image of {img.width} x {img.height} pixels: "
                                   f"accepted 1 to {MAX_CELLS:,} pixels")
            img.load()
            bands = img.getbands()
            arr = np.asarray(img.convert("RGBA" if "A" in bands else
                                         ("L" if len(bands) == 1 else "RGB")), dtype=np.float64)
    except FileNotFoundError as e:
        raise MapFileError(f"{path}: map image not found") from e
    except IsADirectoryError as e:
        raise MapFileError(f"{path}: map image is a directory") from e
    except Image.DecompressionBombError as e:
        raise MapFileError(f"{path}: map image too large: {e}") from e
    except UnidentifiedImageError as e:
        raise MapFileError(f"{path}: cannot read map image: not an image file") from e
    except (OSError, ValueError) as e:
        raise MapFileError(f"{path}: cannot read map image (truncated or corrupt): {e}") from e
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


def map_paths(stem) -> tuple[Path, Path]:
    """The PGM and YAML paths that :func:`save_map` writes for ``stem`` (extension dropped)."""
    stem = Path(stem)
    if stem.suffix in (".pgm", ".yaml"):
        stem = stem.with_suffix("")
    return stem.with_suffix(".pgm"), stem.with_suffix(".yaml")


def save_map(stem, data: np.ndarray, resolution: float, origin, occ: int = 65,
             free: int = 25) -> tuple[Path, Path]:
    """Write ``stem.pgm`` and ``stem.yaml`` as map_saver does; returns both paths.

    The directory must exist (MapFileError otherwise: a typo in a path never makes a tree of
    directories). Each file is written to a temporary name and renamed, so an interrupted save
    leaves the previous map whole. Existing files are replaced: callers that must say so check
    :func:`map_paths` first.
    """
    pgm, yml = map_paths(stem)
    folder = pgm.parent
    if not folder.is_dir():
        raise MapFileError(f"{pgm.with_suffix('')}: cannot write map: directory "
                           f"{folder} does not exist")
    img = grid_to_pixels(data, occ, free)
    header = f"P5\n# CREATOR: omni_slam map_saver {resolution:.3f} m/pix\n"
    header += f"{img.shape[1]} {img.shape[0]}\n255\n"
    text = (f"image: {pgm.name}\nresolution: {resolution:f}\n"
            f"origin: [{origin[0]:f}, {origin[1]:f}, {origin[2]:f}]\n"
            "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n")
    _write_atomic(pgm, header.encode("ascii") + img.tobytes())
    _write_atomic(yml, text.encode("ascii"))
    return pgm, yml


def _write_atomic(path: Path, payload: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_bytes(payload)
        os.replace(tmp, path)
    except OSError as e:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise MapFileError(f"{path}: cannot write map: {e.strerror}") from e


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
    geometry = GridGeometry(origin[0], origin[1], resolution, gray.shape[1], gray.shape[0])
    cols, up = geometry.world_to_grid(np.asarray(xy)[:, 0], np.asarray(xy)[:, 1])
    rows = gray.shape[0] - up  # the image's top row first
    ImageDraw.Draw(img).line(list(zip(cols.tolist(), rows.tolist(), strict=True)),
                             fill=(220, 0, 0), width=1)
    img.save(path)
    return path

