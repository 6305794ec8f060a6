"""map_io against map_server / map_saver's rules, written out here as scalar loops."""
import numpy as np
import pytest
from PIL import Image

from omni_slam.io.map_files import (
    MapFileError,
    load_map,
    map_paths,
    pixels_to_grid,
    save_map,
    save_trajectory_png,
)


def map_server_value(c: float, alpha: float, negate: bool, occ_th: float, free_th: float,
                     mode: str) -> int:
    """image_loader.cpp's rule for one pixel of channel mean ``c``, as a plain scalar function."""
    if negate:
        c = 255.0 - c
    if mode == "raw":
        return int(c)
    occ = (255.0 - c) / 255.0
    if occ > occ_th:
        return 100
    if occ < free_th:
        return 0
    if mode == "trinary" or alpha < 1.0:
        return -1
    return int(1 + 98 * (occ - free_th) / (occ_th - free_th))


def write_yaml(path, image, mode=None, negate=0, occ=0.65, free=0.196, res=0.05):
    text = (f"image: {image}\nresolution: {res}\norigin: [1.0, -2.0, 0.5]\nnegate: {negate}\n"
            f"occupied_thresh: {occ}\nfree_thresh: {free}\n")
    if mode:
        text += f"mode: {mode}\n"
    path.write_text(text)
    return path


def test_round_trip_keeps_every_cell(tmp_path):
    rng = np.random.default_rng(1)
    grid = rng.choice(np.array([-1, 0, 100], dtype=np.int8), size=(7, 11))
    save_map(tmp_path / "m", grid, 0.05, (-3.0, 4.5, 0.0))
    m = load_map(tmp_path / "m.yaml")
    np.testing.assert_array_equal(m.data, grid)
    assert m.resolution == pytest.approx(0.05)
    assert m.origin == pytest.approx((-3.0, 4.5, 0.0))
    assert (m.occupied_thresh, m.free_thresh, m.negate, m.mode) == (0.65, 0.196, False, "trinary")


def test_saver_thresholds_and_orientation(tmp_path):
    grid = np.array([[-1, 0, 25, 26, 64, 65, 100]], dtype=np.int8)
    grid = np.vstack([grid, np.full_like(grid, 100)])  # row 0 (bottom) then row 1 (top)
    pgm, _ = save_map(tmp_path / "t", grid, 0.1, (0, 0, 0))
    img = np.asarray(Image.open(pgm))
    assert img.shape == (2, 7)
    np.testing.assert_array_equal(img[1], [205, 254, 254, 205, 205, 0, 0])  # bottom row last
    np.testing.assert_array_equal(img[0], [0] * 7)
    np.testing.assert_array_equal(
        np.asarray(Image.open(save_map(tmp_path / "u", grid[:1], 0.1, (0, 0, 0), 50, 10)[0])),
        [[205, 254, 205, 205, 0, 0, 0]])


@pytest.mark.parametrize("mode,negate", [("trinary", 0), ("trinary", 1), ("scale", 0),
                                         ("scale", 1), ("raw", 0), ("raw", 1)])
def test_loader_matches_map_server_rule_on_every_grey(tmp_path, mode, negate):
    pixels = np.arange(256, dtype=np.uint8).reshape(16, 16)
    Image.fromarray(pixels).save(tmp_path / "g.pgm")
    m = load_map(write_yaml(tmp_path / "g.yaml", "g.pgm", mode, negate))
    expected = np.array([[map_server_value(float(c), 255, bool(negate), 0.65, 0.196, mode)
                          for c in row] for row in pixels])
    np.testing.assert_array_equal(m.data, np.flipud(expected))


def test_scale_mode_transparent_pixels_are_unknown():
    pixels = np.array([[100.0, 100.0, 10.0]])
    alpha = np.array([[255.0, 0.0, 0.0]])
    got = pixels_to_grid(pixels, alpha, False, 0.65, 0.196, "scale")
    expected = [map_server_value(100.0, a, False, 0.65, 0.196, "scale") for a in (255, 0, 0)]
    assert expected[1] == -1
    expected[2] = map_server_value(10.0, 0, False, 0.65, 0.196, "scale")
    np.testing.assert_array_equal(got[0], expected)


def test_rgb_image_uses_channel_mean(tmp_path):
    rgb = np.zeros((1, 3, 3), dtype=np.uint8)
    rgb[0, 0] = (255, 255, 255)
    rgb[0, 1] = (255, 0, 0)       # mean 85 -> p 0.667 -> occupied
    rgb[0, 2] = (200, 210, 220)   # mean 210 -> p 0.176 -> free
    Image.fromarray(rgb).save(tmp_path / "c.png")
    m = load_map(write_yaml(tmp_path / "c.yaml", "c.png"))
    np.testing.assert_array_equal(m.data, [[0, 100, 0]])


@pytest.mark.parametrize("body", [
    "resolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
    "image: g.pgm\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
    "image: g.pgm\nresolution: 0.05\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
    "free_thresh: 0.2\n",
    "image: g.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
    "free_thresh: 0.2\nmode: fancy\n",
    "image: g.pgm\nresolution: [\n",
    "just a string\n",
])
def test_malformed_yaml_raises_naming_the_file(tmp_path, body):
    Image.fromarray(np.zeros((2, 2), np.uint8)).save(tmp_path / "g.pgm")
    path = tmp_path / "bad.yaml"
    path.write_text(body)
    with pytest.raises(MapFileError, match=str(path)):
        load_map(path)


def test_missing_files_raise_naming_the_file(tmp_path):
    with pytest.raises(MapFileError, match="nothing.yaml"):
        load_map(tmp_path / "nothing.yaml")
    with pytest.raises(MapFileError, match="absent.pgm"):
        load_map(write_yaml(tmp_path / "a.yaml", "absent.pgm"))
    (tmp_path / "junk.pgm").write_bytes(b"P5\n3 x\n255\n")
    with pytest.raises(MapFileError, match="junk.pgm"):
        load_map(write_yaml(tmp_path / "j.yaml", "junk.pgm"))


GOOD = ("image: g.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.2\n")


@pytest.mark.parametrize("old, new, says", [
    ("negate: 0", "negate: 3", "negate must be 0 or 1"),
    ("occupied_thresh: 0.65", "occupied_thresh: 2", "0 <= free_thresh < occupied_thresh <= 1"),
    ("free_thresh: 0.2", "free_thresh: 0.9", "free_thresh 0.9, occupied_thresh 0.65"),
    ("free_thresh: 0.2", "free_thresh: -0.1", "0 <= free_thresh"),
    ("resolution: 0.05", "resolution: .nan", "valid resolution tag"),
    ("resolution: 0.05", "resolution: -0.05", "resolution must be > 0"),
    ("resolution: 0.05", "resolution: '0.05'", "valid resolution tag (got '0.05')"),
    ("origin: [0, 0, 0]", "origin: [0, .inf, 0]", "origin must be a list"),
    ("origin: [0, 0, 0]", "origin: [0, true, 0]", "origin must be a list"),
    ("image: g.pgm", "image: 5", "valid image tag"),
    ("image: g.pgm", "image: ''", "valid image tag"),
    ("negate: 0\n", "negate: 0\nresolution: [\n", "not valid YAML at line 7: expected"),
])
def test_bad_fields_raise_naming_the_file_and_the_field(tmp_path, old, new, says):
    """Every field map_server reads, out of its range, is an error that names it."""
    Image.fromarray(np.zeros((2, 2), np.uint8)).save(tmp_path / "g.pgm")
    load_map(write_body(tmp_path / "good.yaml", GOOD))           # the base case loads
    path = write_body(tmp_path / "bad.yaml", GOOD.replace(old, new))
    with pytest.raises(MapFileError) as err:
        load_map(path)
    assert str(path) in str(err.value) and says in str(err.value), err.value


def write_body(path, body):
    path.write_text(body)
    return path


def test_binary_yaml_is_an_error_naming_the_file(tmp_path):
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"\xff\xfe\x00garbage\x00")
    with pytest.raises(MapFileError, match=f"{path}: not a map description"):
        load_map(path)


def image_bytes(tmp_path, grid):
    pgm, _ = save_map(tmp_path / "src", grid, 0.05, (0, 0, 0))
    return pgm.read_bytes()


@pytest.mark.parametrize("make, says", [
    (lambda raw: raw[: len(raw) - 7], "truncated or corrupt"),        # pixels cut short
    (lambda raw: raw[:14], "truncated or corrupt"),                    # header cut short
    (lambda raw: b"", "not an image"),                                 # empty file
    (lambda raw: b"P5\n0 0\n255\n", "not an image"),                  # zero size
    (lambda raw: b"P5\n8000 8000\n255\n\0", "accepted 1 to 50,000,000"),  # huge
    (lambda raw: b"P5\n100000 100000\n255\n\0", "too large"),      # Pillow's bomb limit
    (lambda raw: b"hello, I am a text file\n", "not an image"),
])
def test_bad_images_raise_naming_the_image(tmp_path, make, says):
    raw = image_bytes(tmp_path, np.zeros((6, 9), np.int8))
    (tmp_path / "g.pgm").write_bytes(make(raw))
    with pytest.raises(MapFileError) as err:
        load_map(write_body(tmp_path / "m.yaml", GOOD))
    assert str(tmp_path / "g.pgm") in str(err.value) and says in str(err.value), err.value


def test_image_that_is_a_directory_raises(tmp_path):
    (tmp_path / "g.pgm").mkdir()
    with pytest.raises(MapFileError, match="g.pgm: map image is a directory"):
        load_map(write_body(tmp_path / "m.yaml", GOOD))


def test_save_needs_an_existing_directory_and_creates_none(tmp_path):
    grid = np.zeros((3, 4), np.int8)
    with pytest.raises(MapFileError, match="does not exist"):
        save_map(tmp_path / "no" / "such" / "map", grid, 0.05, (0, 0, 0))
    assert not (tmp_path / "no").exists()


def test_save_replaces_whole_files_and_leaves_no_temporary(tmp_path):
    first = np.zeros((3, 4), np.int8)
    second = np.full((5, 2), 100, np.int8)
    save_map(tmp_path / "m", first, 0.05, (0, 0, 0))
    pgm, yml = save_map(tmp_path / "m.yaml", second, 0.1, (1, 2, 0))
    assert (pgm, yml) == map_paths(tmp_path / "m")
    np.testing.assert_array_equal(load_map(yml).data, second)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pgm", "m.yaml"]


def test_failed_write_keeps_the_old_map(tmp_path, monkeypatch):
    import os
    save_map(tmp_path / "m", np.zeros((3, 4), np.int8), 0.05, (0, 0, 0))
    before = (tmp_path / "m.pgm").read_bytes()

    def full_disk(src, dst):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "replace", full_disk)
    with pytest.raises(MapFileError, match="m.pgm: cannot write map: No space left"):
        save_map(tmp_path / "m", np.ones((3, 4), np.int8) * 100, 0.05, (0, 0, 0))
    assert (tmp_path / "m.pgm").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pgm", "m.yaml"]


def test_trajectory_png_draws_the_path_in_map_coordinates(tmp_path):
    data = np.zeros((40, 60), dtype=np.int8)       # free, 0.1 m cells, origin (-1, -2)
    data[10, :] = 100                              # a wall along y = -2 + 1.05
    xy = np.array([[0.05, 0.05], [4.05, 0.05]])    # a line along row 21 (from the bottom)
    path = save_trajectory_png(tmp_path / "t.png", data, 0.1, (-1.0, -2.0), xy)
    img = np.asarray(Image.open(path))
    assert img.shape == (40, 60, 3)
    top_row = 40 - 1 - 20                           # image rows are top first
    assert tuple(img[top_row, 30]) == (220, 0, 0)  # on the path, x = 2.05 m -> column 30
    assert tuple(img[top_row, 5]) == (254, 254, 254)  # x = -0.45 m: before the path starts
    assert tuple(img[40 - 1 - 10, 5]) == (0, 0, 0)    # the wall
