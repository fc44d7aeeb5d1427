import cv2
import numpy as np

from grasping.dataset import bop


def test_depth_png_round_trip_in_tenths_of_mm():
    depth = np.array([[0.0, 0.61234, 6.6]], dtype=np.float32)  # 6.6 m is beyond 16 bits
    img = cv2.imdecode(np.frombuffer(bop.depth_png(depth), np.uint8), cv2.IMREAD_UNCHANGED)
    assert img.dtype == np.uint16
    np.testing.assert_array_equal(img, [[0, 6123, 0]])
    assert abs(img[0, 1] * bop.DEPTH_SCALE / 1000 - 0.61234) < 1e-4


def test_gt_entry_writes_the_pose_in_mm():
    R = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    entry = bop.gt_entry(3, R, np.array([0.0, 0.1, 1.0]))
    np.testing.assert_allclose(entry["cam_t_m2c"], [0.0, 100.0, 1000.0])
    assert entry["obj_id"] == 3 and entry["cam_R_m2c"] == R.ravel().tolist()


def test_gt_info_counts_and_bbox():
    visib = np.zeros((5, 6), bool)
    visib[1:3, 2:5] = True
    valid = np.ones_like(visib)
    valid[1, 2] = False
    valid[4, 4] = False
    full = visib | np.eye(5, 6, dtype=bool)
    info = bop.gt_info_entry(visib, valid, full=full)
    assert info["bbox_visib"] == [2, 1, 3, 2] and info["px_count_visib"] == 6
    assert info["px_count_all"] == 10 and info["visib_fract"] == 0.6 and info["bbox_obj"] == [0, 0, 5, 5]
    assert info["px_count_valid"] == 8  # over the full silhouette, as BOP defines it
    assert bop.gt_info_entry(visib, valid) == {"bbox_visib": [2, 1, 3, 2], "px_count_visib": 6, "px_count_valid": 5}


def test_silhouette_of_a_square_covers_the_pixel_centres_inside():
    K = np.array([[100.0, 0, 10], [0, 100, 10], [0, 0, 1]])
    # a 4.1 x 4.1 px square at 1 m, corners at pixel coordinates 7.95 .. 12.05
    square = np.array([[x, y, 0.0] for x in (-0.0205, 0.0205) for y in (-0.0205, 0.0205)]) + [0.0, 0.0, 0.0]
    mask, box, n = bop.silhouette([square], np.eye(3), np.array([0.0, 0.0, 1.0]), K, 20, 20)
    assert n == 25 and mask.sum() == 25 and box == [8, 8, 5, 5]
    assert mask[8:13, 8:13].all()
    # two overlapping parts: their union; one cut by the image border counts beyond it
    mask, box, n = bop.silhouette([square, square + [0.02, 0, 0]], np.eye(3), np.array([0.09, 0.0, 1.0]), K, 20, 20)
    assert box == [17, 8, 7, 5] and n == 35 and mask.sum() == 15


def test_ply_bytes_are_binary_little_endian_in_the_given_units():
    v = np.array([[0, 0, 0], [10.5, 0, 0], [0, 20, 0]], float)
    data = bop.ply_bytes(v, np.array([[0, 1, 2]]), "mm")
    header, body = data.split(b"end_header\n")
    lines = header.decode().splitlines()
    assert lines[:3] == ["ply", "format binary_little_endian 1.0", "comment mm"]
    assert "element vertex 3" in lines and "element face 1" in lines
    np.testing.assert_array_equal(np.frombuffer(body[:36], "<f4").reshape(3, 3), v)
    assert body[36] == 3 and np.frombuffer(body[37:], "<i4").tolist() == [0, 1, 2]


def test_model_info_of_a_box():
    box = np.array([[x, y, z] for x in (-5, 5) for y in (-2, 2) for z in (0, 3)], float)
    info = bop.model_info(box)
    assert info == {"diameter": round(float(np.sqrt(100 + 16 + 9)), 6), "min_x": -5.0, "min_y": -2.0, "min_z": 0.0,
                    "size_x": 10.0, "size_y": 4.0, "size_z": 3.0}


def test_root_camera_keys():
    K = np.array([[500.0, 0, 320], [0, 501, 240], [0, 0, 1]])
    assert bop.root_camera(K, 640, 480) == {"cx": 320.0, "cy": 240.0, "depth_scale": 0.1, "fx": 500.0,
                                            "fy": 501.0, "height": 480, "width": 640}
