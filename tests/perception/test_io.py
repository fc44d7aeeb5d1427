"""Input validation: every bad RGB, depth and camera file gives an InputError naming the file."""

import json
import struct
import time
import zlib

import cv2
import numpy as np
import pytest

from graspchain.errors import InputError
from perception import io as pio

K = [600.0, 0, 319.5, 0, 600.0, 239.5, 0, 0, 1]


def _png(path, image):
    ok, buf = cv2.imencode(".png", image)
    assert ok
    path.write_bytes(buf.tobytes())
    return path


def _camera(path, **entry):
    data = {"cam_K": K, "depth_scale": 0.1, **entry}
    data = {k: v for k, v in data.items() if v is not None}
    path.write_text(json.dumps(data))
    return path


def _error(fn, *args) -> str:
    with pytest.raises(InputError) as info:
        fn(*args)
    return str(info.value)


def test_reads_valid_files(tmp_path):
    rgb = np.zeros((4, 5, 3), np.uint8)
    rgb[..., 0] = 200  # red in RGB order
    _png(tmp_path / "rgb.png", rgb[..., ::-1])
    depth = np.full((4, 5), 7000, np.uint16)
    _png(tmp_path / "depth.png", depth)
    R = np.eye(3)
    cam = pio.read_camera(_camera(tmp_path / "cam.json", cam_R_w2c=R.ravel().tolist(), cam_t_w2c=[0, 0, 800.0],
                                  width=5, height=4))
    out = pio.read_rgb(tmp_path / "rgb.png")
    assert out.shape == (4, 5, 3) and out[0, 0, 0] == 200 and out[0, 0, 2] == 0
    d = pio.read_depth(tmp_path / "depth.png", (5, 4))
    np.testing.assert_allclose(pio.depth_to_metres(d, cam.depth_scale), 0.7)
    assert cam.K[0, 0] == 600 and cam.t[2] == pytest.approx(0.8) and cam.width == 5


def test_missing_files(tmp_path):
    assert "RGB image not found" in _error(pio.read_rgb, tmp_path / "no.png")
    assert "depth image not found" in _error(pio.read_depth, tmp_path / "no.png")
    msg = _error(pio.read_camera, tmp_path / "no.json")
    assert str(tmp_path / "no.json") in msg and "not found" in msg


def test_rgb_must_be_8bit_3_channel(tmp_path):
    grey = _png(tmp_path / "grey.png", np.zeros((4, 4), np.uint8))
    assert "8-bit grey" in _error(pio.read_rgb, grey) and "expected an 8-bit 3-channel" in _error(pio.read_rgb, grey)
    deep = _png(tmp_path / "deep.png", np.zeros((4, 4, 3), np.uint16))
    assert "16-bit RGB" in _error(pio.read_rgb, deep)
    rgba = _png(tmp_path / "rgba.png", np.zeros((4, 4, 4), np.uint8))
    assert "RGBA" in _error(pio.read_rgb, rgba)
    text = tmp_path / "text.png"
    text.write_text("not a png")
    assert "not a PNG" in _error(pio.read_rgb, text)


def test_depth_must_be_16bit_and_of_the_rgb_size(tmp_path):
    d8 = _png(tmp_path / "d8.png", np.ones((4, 5), np.uint8))
    msg = _error(pio.read_depth, d8, (5, 4))
    assert str(d8) in msg and "8-bit grey" in msg and "16-bit single-channel" in msg
    d16 = _png(tmp_path / "d16.png", np.ones((4, 6), np.uint16))
    msg = _error(pio.read_depth, d16, (5, 4))
    assert "6x4" in msg and "expected 5x4" in msg


def test_all_zero_depth(tmp_path):
    d = _png(tmp_path / "zero.png", np.zeros((4, 5), np.uint16))
    msg = _error(pio.read_depth, d, (5, 4))
    assert str(d) in msg and "all pixels are 0" in msg


def test_truncated_png(tmp_path):
    good = _png(tmp_path / "good.png", np.random.default_rng(0).integers(0, 255, (50, 60, 3), dtype=np.uint8))
    cut = tmp_path / "cut.png"
    cut.write_bytes(good.read_bytes()[:200])
    assert "cannot be decoded" in _error(pio.read_rgb, cut)


def test_decompression_bomb_is_refused_from_the_header(tmp_path):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", 100000, 100000, 8, 2, 0, 0, 0)
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(pio.PNG_SIGNATURE + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 1000))
                     + chunk(b"IEND", b""))
    t0 = time.perf_counter()
    msg = _error(pio.read_rgb, bomb)
    assert time.perf_counter() - t0 < 0.5
    assert "100000x100000" in msg and "at most" in msg


@pytest.mark.parametrize("entry, expected", [
    ({"cam_K": None}, "'cam_K' is missing"),
    ({"depth_scale": None}, "'depth_scale' is missing"),
    ({"cam_K": [0, 0, 319.5, 0, 600, 239.5, 0, 0, 1]}, "positive focal lengths"),
    ({"cam_K": [600, 0, 319.5, 0, -600, 239.5, 0, 0, 1]}, "positive focal lengths"),
    ({"cam_K": [600, 0, 319.5]}, "list of 9 numbers"),
    ({"cam_K": [600, 0, 319.5, 0, 600, 239.5, 0, 0, 2]}, "[fx, s, cx, 0, fy, cy, 0, 0, 1]"),
    ({"depth_scale": 0}, "positive number"),
    ({"depth_scale": "1"}, "positive number"),
    ({"cam_R_w2c": [1, 0, 0, 0, 1, 0, 0, 0, 1]}, "both 'cam_R_w2c' and 'cam_t_w2c'"),
    ({"cam_R_w2c": [1, 0, 0, 0, 2, 0, 0, 0, 1], "cam_t_w2c": [0, 0, 0]}, "rotation matrix"),
    ({"width": 0}, "positive integer"),
    ({"cam_k": K}, "unknown key(s) 'cam_k'"),
])
def test_bad_camera_files(tmp_path, entry, expected):
    path = _camera(tmp_path / "cam.json", **entry)
    msg = _error(pio.read_camera, path)
    assert str(path) in msg and expected in msg and "\n" not in msg


@pytest.mark.parametrize("text", ['{"cam_K": [NaN, 0, 1, 0, 1, 1, 0, 0, 1], "depth_scale": 1}',
                                  '{"cam_K": [1, 0, 1, 0, 1, 1, 0, 0, 1], "depth_scale": Infinity}',
                                  '{"cam_K": [1, 0, 1, 0, 1e999, 1, 0, 0, 1], "depth_scale": 1}'])
def test_non_finite_camera_values(tmp_path, text):
    path = tmp_path / "cam.json"
    path.write_text(text)
    msg = _error(pio.read_camera, path)
    assert str(path) in msg and "finite" in msg


def test_bad_json_and_scene_views(tmp_path):
    path = tmp_path / "cam.json"
    path.write_text("{oops")
    assert "not valid JSON" in _error(pio.read_camera, path)
    scene = tmp_path / "scene_camera.json"
    scene.write_text(json.dumps({"0": {"cam_K": K, "depth_scale": 0.1}}))
    assert pio.read_scene_camera(scene, 0).depth_scale == 0.1
    assert "no view 3" in _error(pio.read_scene_camera, scene, 3)


def test_camera_size_must_match_the_images(tmp_path):
    cam = pio.read_camera(_camera(tmp_path / "cam.json", width=640, height=480))
    msg = _error(pio.check_size, cam, np.zeros((4, 5, 3), np.uint8), "cam.json")
    assert "640x480" in msg and "5x4" in msg


@pytest.mark.parametrize("entry, expected", [
    ({"cam_K": [1e-300, 0, 319.5, 0, 1e-300, 239.5, 0, 0, 1]}, "'cam_K' fx: expected a focal length (px) in [1, 1e+06], got 1e-300"),
    ({"cam_K": [600, 0, 1e308, 0, 600, 239.5, 0, 0, 1]}, "'cam_K' cx: expected a principal point (px) in [0, 16384], got 1e+308"),
    ({"cam_K": [600, 0, 319.5, 0, 600, -5, 0, 0, 1]}, "'cam_K' cy"),
    ({"cam_K": [600, 700, 319.5, 0, 600, 239.5, 0, 0, 1]}, "'cam_K' s: expected a skew"),
    ({"depth_scale": 1e-300}, "'depth_scale': expected a positive number (mm per depth unit) in [0.001, 100], got 1e-300"),
    ({"depth_scale": 10 ** 400}, "'depth_scale': expected a positive number"),
    ({"cam_R_w2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_w2c": [0, 0, 8e302]}, "'cam_t_w2c'[2]: expected a translation (mm) in [-100000, 100000], got 8e+302"),
    ({"cam_R_w2c": [1e300, 0, 0, 0, 1e300, 0, 0, 0, 1e300], "cam_t_w2c": [0, 0, 0]}, "rotation matrix"),
    ({"cam_R_w2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_w2c": [0, 0, 10 ** 400]}, "'cam_t_w2c': expected finite numbers"),
    ({"width": 10 ** 9}, "'width': expected a positive integer (pixels) in [1, 16384], got 1000000000"),
])
def test_out_of_range_camera_values_name_field_range_and_value(tmp_path, entry, expected):
    import warnings

    path = _camera(tmp_path / "cam.json", **entry)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning before the error
        msg = _error(pio.read_camera, path)
    assert msg.startswith(str(path)) and expected in msg and "\n" not in msg


def test_deeply_nested_camera_json(tmp_path):
    path = tmp_path / "cam.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    assert "too deeply" in _error(pio.read_camera, path)


def test_corrupt_png_gives_our_line_only(tmp_path, capfd):
    good = _png(tmp_path / "good.png", np.random.default_rng(0).integers(0, 60000, (50, 60), dtype=np.uint16))
    data = good.read_bytes()
    cut, flipped = tmp_path / "cut.png", tmp_path / "flipped.png"
    cut.write_bytes(data[:-20])
    flipped.write_bytes(data[:100] + bytes([data[100] ^ 0xFF]) + data[101:])
    for path in (cut, flipped):
        assert "cannot be decoded" in _error(pio.read_depth, path)
    assert capfd.readouterr().err == ""  # libpng's own "libpng error: ..." line is silenced


# -- fuzz: a few hundred generated bad inputs, in-process ------------------------------------------
_BAD_NUMBERS = [0, -1, 1e-300, 1e308, -1e308, 10 ** 400, float("nan"), float("inf"), "1", None, True, [], {}]


def _bad_camera_text(rng, valid: dict) -> str:
    entry = json.loads(json.dumps(valid))
    how = rng.integers(9)
    if how == 0:  # a number of cam_K, cam_R_w2c or cam_t_w2c replaced
        key = ("cam_K", "cam_R_w2c", "cam_t_w2c")[rng.integers(3)]
        entry[key][rng.integers(len(entry[key]))] = _BAD_NUMBERS[rng.integers(len(_BAD_NUMBERS))]
    elif how == 1:  # a whole value replaced
        key = list(entry)[rng.integers(len(entry))]
        entry[key] = _BAD_NUMBERS[rng.integers(len(_BAD_NUMBERS))]
    elif how == 2:  # a key dropped or misspelt
        key = list(entry)[rng.integers(len(entry))]
        value = entry.pop(key)
        if rng.random() < 0.5:
            entry[key.upper()] = value
    elif how == 3:  # a list of the wrong length
        key = ("cam_K", "cam_R_w2c", "cam_t_w2c")[rng.integers(3)]
        entry[key] = entry[key][: rng.integers(len(entry[key]))]
    elif how == 4:  # every translation times a huge factor
        entry["cam_t_w2c"] = [v * 10.0 ** rng.integers(6, 308) for v in entry["cam_t_w2c"]]
    elif how == 5:  # the focal lengths or the depth scale scaled far off
        factor = 10.0 ** (int(rng.integers(7, 300)) * (1 if rng.random() < 0.5 else -1))
        if rng.random() < 0.5:
            entry["depth_scale"] *= factor
        else:
            entry["cam_K"] = [v * factor for v in entry["cam_K"]]
    text = json.dumps(entry, allow_nan=True)
    if how == 6:  # cut short
        return text[: rng.integers(len(text))]
    if how == 7:  # nested deep
        depth = int(rng.integers(2_000, 200_000))
        return "[" * depth + "]" * depth
    if how == 8:  # random bytes
        return rng.bytes(int(rng.integers(1, 200))).decode("latin-1")
    return text


def _bad_png_bytes(rng, good: bytes) -> bytes:
    how = rng.integers(4)
    if how == 0:
        return good[: rng.integers(len(good))]
    if how == 1:
        data = bytearray(good)
        for i in rng.integers(8, len(good), int(rng.integers(1, 5))):
            data[i] ^= int(rng.integers(1, 256))
        return bytes(data)
    if how == 2:
        return good[:16] + struct.pack(">II", *rng.integers(0, 2**32, 2, dtype=np.uint64).tolist()) + good[24:]
    return pio.PNG_SIGNATURE + rng.bytes(int(rng.integers(0, 300)))


def _bad_root_camera_text(rng, valid: dict) -> str:
    entry = dict(valid)
    how = rng.integers(5)
    key = list(entry)[rng.integers(len(entry))]
    if how == 0:  # a value replaced
        entry[key] = _BAD_NUMBERS[rng.integers(len(_BAD_NUMBERS))]
    elif how == 1:  # a key dropped or misspelt
        value = entry.pop(key)
        if rng.random() < 0.5:
            entry[key.upper()] = value
    elif how == 2:  # a value scaled far off
        entry[key] = entry[key] * 10.0 ** (int(rng.integers(7, 300)) * (1 if rng.random() < 0.5 else -1))
    text = json.dumps(entry, allow_nan=True)
    if how == 3:
        return text[: rng.integers(len(text))]
    if how == 4:  # a documented key of the other form added
        return json.dumps({**entry, "cam_K": K} if rng.random() < 0.5 else {**entry, "cam_t_w2c": [0, 0, 0]})
    return text


def _bad_file_bytes(rng, good: bytes, signature: bytes, size_at: int) -> bytes:
    """``good`` cut short, with a few bytes flipped, with its declared size replaced (at byte
    ``size_at``) or a bare ``signature`` followed by random bytes."""
    how = rng.integers(4)
    if how == 0:
        return good[: rng.integers(len(good))]
    if how == 1:
        data = bytearray(good)
        for i in rng.integers(len(signature), len(good), int(rng.integers(1, 5))):
            data[i] ^= int(rng.integers(1, 256))
        return bytes(data)
    if how == 2:
        return good[:size_at] + rng.bytes(4) + good[size_at + 4:]
    return signature + rng.bytes(int(rng.integers(0, 300)))


def _outcome(fn, *args):
    try:
        fn(*args)
    except InputError as exc:
        assert "\n" not in str(exc) and str(args[0]) in str(exc), str(exc)
        return "error"
    return "read"


def test_fuzz_camera_and_image_readers(tmp_path, capfd):
    import warnings

    rng = np.random.default_rng(27)
    valid = {"cam_K": K, "depth_scale": 0.1, "cam_R_w2c": [1, 0, 0, 0, -1, 0, 0, 0, -1],
             "cam_t_w2c": [10.0, -20.0, 900.0], "width": 8, "height": 6, "view_level": 1, "elev": 30, "mode": 0}
    root = {**ROOT, "width": 8, "height": 6}
    rgb = _png(tmp_path / "rgb.png", rng.integers(0, 255, (6, 8, 3), dtype=np.uint8)).read_bytes()
    depth = _png(tmp_path / "depth.png", rng.integers(1, 60000, (6, 8), dtype=np.uint16)).read_bytes()
    jpeg = _jpeg(tmp_path / "rgb.jpg", rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)).read_bytes()
    np.save(tmp_path / "depth.npy", rng.uniform(0.3, 2.0, (6, 8)))
    npy = (tmp_path / "depth.npy").read_bytes()
    sof = jpeg.index(b"\xff\xc0") + 5
    readers = [(_bad_png_bytes, rgb, pio.read_rgb), (_bad_png_bytes, depth, pio.read_depth)]
    readers += [(lambda r, g, sig=sig, at=at: _bad_file_bytes(r, g, sig, at), good, fn)
                for sig, at, good, fn in ((pio.JPEG_SIGNATURE, sof, jpeg, pio.read_rgb),
                                          (pio.NPY_SIGNATURE, npy.index(b"(6, 8)"), npy, pio.read_depth))]
    outcomes = []
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for i in range(300):
            cam = tmp_path / f"cam{i}.json"
            cam.write_bytes(_bad_camera_text(rng, valid).encode("utf-8", "surrogatepass"))
            outcomes.append(_outcome(pio.read_camera, cam))
        for i in range(100):
            cam = tmp_path / f"root{i}.json"
            cam.write_text(_bad_root_camera_text(rng, root))
            outcomes.append(_outcome(pio.read_camera, cam))
        for i in range(300):
            bad, good, fn = readers[i % len(readers)]
            path = tmp_path / f"img{i}"
            path.write_bytes(bad(rng, good))
            outcomes.append(_outcome(fn, path) if fn is pio.read_rgb else _outcome(fn, path, (8, 6)))
    assert outcomes.count("error") >= 0.9 * len(outcomes), outcomes.count("read")
    assert capfd.readouterr().err == ""


# -- the BOP camera forms, JPEG colour and float depth ----------------------------------------------
ROOT = {"cx": 319.5, "cy": 239.5, "fx": 600.0, "fy": 600.0, "depth_scale": 0.1, "width": 5, "height": 4}


def _json(path, data):
    path.write_text(json.dumps(data))
    return path


def test_root_camera_json(tmp_path):
    cam = pio.read_camera(_json(tmp_path / "camera.json", ROOT))
    np.testing.assert_array_equal(cam.K, np.array(K).reshape(3, 3))
    assert cam.depth_scale == 0.1 and cam.R is None and (cam.width, cam.height) == (5, 4)
    no_scale = pio.read_camera(_json(tmp_path / "noscale.json", {k: v for k, v in ROOT.items() if k != "depth_scale"}))
    assert no_scale.depth_scale is None
    metres = np.full((4, 5), 0.7, np.float32)
    assert pio.depth_in_metres(metres, no_scale, "noscale.json") is metres  # float metres need no scale
    msg = _error(pio.depth_in_metres, np.ones((4, 5), np.uint16), no_scale, "noscale.json")
    assert msg.startswith("noscale.json") and "'depth_scale' is missing" in msg and "16-bit PNG" in msg


@pytest.mark.parametrize("change, expected", [
    ({"fov": 60}, "unknown key(s) 'fov'"),
    ({"width": None}, "'width' is missing"),
    ({"fx": 1e-300}, "'fx': expected a focal length (px) in [1, 1e+06], got 1e-300"),
    ({"cy": -3}, "'cy': expected a principal point (px) in [0, 16384], got -3"),
    ({"fy": "600"}, "'fy': expected a number (px)"),
    ({"depth_scale": 0}, "'depth_scale': expected a positive number"),
    ({"height": 2.5}, "'height': expected a positive integer"),
    ({"cam_R_w2c": [1, 0, 0, 0, 1, 0, 0, 0, 1]}, "unknown key(s) 'cam_R_w2c'"),
])
def test_bad_root_camera_json(tmp_path, change, expected):
    data = {k: v for k, v in {**ROOT, **change}.items() if v is not None}
    path = _json(tmp_path / "camera.json", data)
    msg = _error(pio.read_camera, path)
    assert msg.startswith(str(path)) and expected in msg and "\n" not in msg


def test_scene_camera_entry_optional_keys(tmp_path):
    plain = pio.read_camera(_camera(tmp_path / "plain.json"))
    extra = pio.read_camera(_camera(tmp_path / "extra.json", view_level=2, elev=45, mode=0))
    np.testing.assert_array_equal(plain.K, extra.K)
    assert extra.depth_scale == plain.depth_scale and extra.R is None
    msg = _error(pio.read_camera, _camera(tmp_path / "bad.json", elev="high"))
    assert "'elev': expected a number" in msg
    assert "unknown key(s) 'fx'" in _error(pio.read_camera, _camera(tmp_path / "mixed.json", fx=600))
    whole = _json(tmp_path / "scene_camera.json", {"0": {"cam_K": K, "depth_scale": 0.1}})
    assert "a whole scene_camera.json" in _error(pio.read_camera, whole)


def _jpeg(path, image_rgb, quality=95):
    ok, buf = cv2.imencode(".jpg", image_rgb[..., ::-1] if image_rgb.ndim == 3 else image_rgb,
                           [cv2.IMWRITE_JPEG_QUALITY, quality])
    assert ok
    path.write_bytes(buf.tobytes())
    return path


def test_jpeg_colour(tmp_path, capfd):
    rgb = np.zeros((48, 64, 3), np.uint8)
    rgb[:, :32] = (200, 30, 30)
    rgb[:, 32:] = (30, 30, 200)
    out = pio.read_rgb(_jpeg(tmp_path / "rgb.jpg", rgb)).astype(int)
    assert out.shape == (48, 64, 3)  # RGB order; lossy, and chroma blurs across the edge
    assert np.abs(out[:, :24] - (200, 30, 30)).max() <= 6 and np.abs(out[:, 40:] - (30, 30, 200)).max() <= 6
    grey = _jpeg(tmp_path / "grey.jpg", rgb[..., 0])
    assert "8-bit 1-component JPEG" in _error(pio.read_rgb, grey)
    data = (tmp_path / "rgb.jpg").read_bytes()
    cut = tmp_path / "cut.jpg"
    cut.write_bytes(data[: len(data) // 2])
    assert "truncated JPEG" in _error(pio.read_rgb, cut)
    noisy = _jpeg(tmp_path / "noisy.jpg", np.random.default_rng(0).integers(0, 255, (40, 50, 3), dtype=np.uint8))
    flipped = bytearray(noisy.read_bytes())
    flipped[len(flipped) // 2] ^= 0xFF  # in the entropy-coded data: libjpeg decodes it, reporting corrupt data
    (tmp_path / "flipped.jpg").write_bytes(bytes(flipped))
    assert "corrupt JPEG data" in _error(pio.read_rgb, tmp_path / "flipped.jpg")
    assert capfd.readouterr().err == ""  # libjpeg's "Corrupt JPEG data: ..." line is silenced
    bomb = bytearray(data)
    sof = bomb.index(b"\xff\xc0")
    bomb[sof + 5:sof + 9] = struct.pack(">HH", 60000, 60000)
    (tmp_path / "bomb.jpg").write_bytes(bytes(bomb))
    t0 = time.perf_counter()
    assert "60000x60000" in _error(pio.read_rgb, tmp_path / "bomb.jpg")
    assert time.perf_counter() - t0 < 0.5


def test_float_depth_npy(tmp_path):
    depth = np.full((4, 5), 0.7)
    depth[0, 0], depth[0, 1] = np.nan, 0.0
    np.save(tmp_path / "d.npy", depth)
    out = pio.read_depth(tmp_path / "d.npy", (5, 4))
    assert out.dtype == np.float32 and out[0, 0] == 0 and out[0, 1] == 0 and out[1, 1] == np.float32(0.7)
    np.save(tmp_path / "f32.npy", depth.astype(">f4"))  # big-endian float32 is read too
    np.testing.assert_array_equal(pio.read_depth(tmp_path / "f32.npy", (5, 4)), out)


@pytest.mark.parametrize("array, expected", [
    (np.full((4, 6), 0.7), "6x4 pixels (expected 5x4"),
    (np.full((4, 5, 1), 0.7), "shape (4, 5, 1) (expected (H, W))"),
    (np.full((4, 5), np.nan), "no valid reading (all pixels are NaN or 0)"),
    (np.zeros((4, 5), np.float32), "no valid reading"),
    (np.full((4, 5), -0.5), "in [0.001, 100] (NaN or 0 = no reading), got -0.5 at row 0, column 0"),
    (np.full((4, 5), np.inf), "got inf"),
    (np.full((4, 5), 1e300), "got 1e+300"),
    (np.full((4, 5), 700, np.uint16), "dtype uint16 (expected float32 or float64 metres)"),
    (np.empty((4, 5), dtype=object), "an object array (pickled)"),
])
def test_bad_float_depth(tmp_path, array, expected):
    path = tmp_path / "d.npy"
    if array.dtype == object:  # the header np.save writes before an object array's pickle; no pickle written
        with open(path, "wb") as fh:
            np.lib.format.write_array_header_1_0(fh, {"descr": "|O", "fortran_order": False, "shape": array.shape})
    else:
        np.save(path, array)
    msg = _error(pio.read_depth, path, (5, 4))
    assert msg.startswith(str(path)) and expected in msg and "\n" not in msg


def test_truncated_or_bad_npy(tmp_path):
    np.save(tmp_path / "good.npy", np.full((40, 50), 0.7))
    data = (tmp_path / "good.npy").read_bytes()
    (tmp_path / "cut.npy").write_bytes(data[:-8])
    assert "truncated" in _error(pio.read_depth, tmp_path / "cut.npy", (50, 40))
    (tmp_path / "head.npy").write_bytes(data[:20])
    assert "corrupt header" in _error(pio.read_depth, tmp_path / "head.npy", (50, 40))
    bomb = data.replace(b"(40, 50)", b"(99999, 99999)")
    (tmp_path / "bomb.npy").write_bytes(bomb)
    assert "99999x99999" in _error(pio.read_depth, tmp_path / "bomb.npy")


def test_ply_bytes():
    points = np.array([[0.1, -0.2, 0.3], [1.0, 2.0, 3.0]])
    colours = np.array([[255, 0, 10], [1, 2, 3]], np.uint8)
    data = pio.ply_bytes(points, colours, "world")
    header, body = data.split(b"end_header\n")
    assert b"binary_little_endian" in header and b"element vertex 2" in header and b"world frame" in header
    vertex = np.frombuffer(body, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"),
                                        ("b", "u1")])
    np.testing.assert_allclose(np.stack([vertex["x"], vertex["y"], vertex["z"]], 1), points, rtol=1e-6)
    assert vertex["r"].tolist() == [255, 1] and vertex["b"].tolist() == [10, 3]
