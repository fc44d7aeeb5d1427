import numpy as np
import pybullet as p

from sim.camera import Camera, Intrinsics, decode_segmentation, depth_from_buffer, orbit_pose


def _camera(roll_deg=0.0):
    intr = Intrinsics(600.0, 610.0, 300.3, 250.7, 640, 480)
    R, t = orbit_pose([0.02, -0.03, 0.0], 0.8, np.radians(50), np.radians(25), np.radians(roll_deg))
    return Camera(intr, R, t)


def test_depth_conversion_against_the_table_plane(world):
    for roll in (0.0, 90.0):
        cam = _camera(roll)
        frame = cam.render(world.bullet)
        uid, _ = frame.instance_ids()
        v, u = np.nonzero(uid == world.table_id)
        z = frame.depth[v, u].astype(float)
        K = cam.intrinsics
        pc = np.c_[(u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z]
        pw = (pc - cam.t) @ cam.R
        top = (np.abs(pw[:, 0]) < 0.55) & (np.abs(pw[:, 1]) < 0.35)
        assert top.sum() > 50000
        assert np.max(np.abs(pw[top, 2])) < 5e-5  # 0.05 mm


def test_depth_buffer_formula():
    near, far = 0.1, 5.0
    z = np.array([0.2, 1.0, 3.0])
    d = (far - far * near / z) / (far - near)  # inverse of the conversion
    np.testing.assert_allclose(depth_from_buffer(d, near, far), z, rtol=1e-6)
    assert depth_from_buffer(np.array([1.0]), near, far)[0] == 0.0


def test_projection_lands_on_rendered_pixels(world):
    cam = _camera()
    b = world.bullet
    target = np.array([0.08, 0.05, 0.03])
    shape = b.createCollisionShape(p.GEOM_SPHERE, radius=0.005)
    vis = b.createVisualShape(p.GEOM_SPHERE, radius=0.005)
    body = b.createMultiBody(0, shape, vis, basePosition=target.tolist())
    uid, _ = cam.render(b).instance_ids()
    v, u = np.nonzero(uid == body)
    uv, _ = cam.project(target[None])
    assert np.hypot(u.mean() - uv[0, 0], v.mean() - uv[0, 1]) < 0.6


def test_mask_decoding():
    seg = np.array([[-1, 5, 5 + (1 << 24), 7 + (3 << 24)]])
    uid, link = decode_segmentation(seg)
    np.testing.assert_array_equal(uid, [[-1, 5, 5, 7]])
    np.testing.assert_array_equal(link, [[-1, -1, 0, 2]])


def test_mask_decoding_on_a_rendered_multilink_body(world):
    b = world.bullet
    box = b.createCollisionShape(p.GEOM_BOX, halfExtents=[0.03, 0.03, 0.03])
    vis = b.createVisualShape(p.GEOM_BOX, halfExtents=[0.03, 0.03, 0.03])
    body = b.createMultiBody(0, box, vis, basePosition=[0, 0, 0.03], linkMasses=[0], linkCollisionShapeIndices=[box],
                             linkVisualShapeIndices=[vis], linkPositions=[[0.1, 0, 0]],
                             linkOrientations=[[0, 0, 0, 1]], linkInertialFramePositions=[[0, 0, 0]],
                             linkInertialFrameOrientations=[[0, 0, 0, 1]], linkParentIndices=[0],
                             linkJointTypes=[p.JOINT_FIXED], linkJointAxis=[[0, 0, 1]])
    uid, link = _camera().render(b).instance_ids()
    assert set(np.unique(link[uid == body])) == {-1, 0}
    assert (uid == world.table_id).any() and (uid == world.floor_id).any()


def test_exposure_scales_clips_and_keeps_a_uniform_dimming_uniform():
    from sim.camera import Exposure

    rgb = np.array([[[100, 50, 200], [50, 25, 100]]], np.uint8)  # a colour and the same at half light
    assert Exposure().apply(rgb) is rgb
    out = Exposure(gain=1.5, gamma=0.8).apply(rgb).astype(float)
    assert out[0, 0, 2] == 255  # 1.5 * 200 clipped
    ratio = out[0, 1, :2] / out[0, 0, :2]
    np.testing.assert_allclose(ratio, 0.5 ** 0.8, atol=0.01)
