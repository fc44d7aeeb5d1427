import numpy as np
import pytest

from sim.objects.meshcache import convex_pieces_obj, visual_obj


def test_one_group_per_piece_and_content_addressed():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    path = convex_pieces_obj([cube, cube + [0, 0, 2]])
    text = open(path).read()
    assert text.count("\no ") + text.startswith("o ") == 2
    assert convex_pieces_obj([cube, cube + [0, 0, 2]]) == path
    assert convex_pieces_obj([cube]) != path


def _slow_obj(v, idx, normals, uvs) -> str:
    """The OBJ text formatted value by value (how the cache wrote it before it formatted blocks)."""
    f = np.asarray(idx).reshape(-1, 3) + 1
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in v]
    if uvs is not None:
        lines += [f"vt {a:.5f} {b:.5f}" for a, b in uvs]
    if normals is not None:
        lines += [f"vn {a:.5f} {b:.5f} {c:.5f}" for a, b, c in normals]
    if uvs is not None and normals is not None:
        lines += [f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}" for a, b, c in f]
    elif normals is not None:
        lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in f]
    elif uvs is not None:
        lines += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in f]
    else:
        lines += [f"f {a} {b} {c}" for a, b, c in f]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("with_normals", [False, True])
@pytest.mark.parametrize("with_uvs", [False, True])
def test_visual_text_matches_value_by_value_formatting(with_normals, with_uvs):
    rng = np.random.default_rng(3)
    v = rng.normal(0, 0.1, (50, 3))
    v[0] = [-0.0000004, 0.0000005, -0.0]  # signs of values that round to zero, ties
    idx = rng.integers(0, 50, 90)
    normals = rng.normal(size=(50, 3)) if with_normals else None
    uvs = rng.uniform(size=(50, 2)) if with_uvs else None
    for _ in range(2):  # the second time the face lines come from the in-memory cache
        assert open(visual_obj(v, idx, normals, uvs)).read() == _slow_obj(v, idx, normals, uvs)


def test_a_damaged_cache_file_is_rewritten():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.5]], dtype=float)
    path = visual_obj(v, np.array([0, 1, 2]))
    good = open(path).read()
    for damaged in ("", good[:-3], good + "v 9 9 9\n"):  # empty or cut short by a power cut, or appended to
        with open(path, "w") as fh:
            fh.write(damaged)
        assert visual_obj(v, np.array([0, 1, 2])) == path and open(path).read() == good


def test_convex_hull_is_trimesh_s_hull():
    import trimesh

    from sim.objects.meshcache import convex_hull
    from sim.objects.registry import PRESETS, random_bottle

    rng = np.random.default_rng(0)
    clouds = random_bottle(rng).collision_pieces() + PRESETS["bottle-a"].collision_pieces()
    clouds += [rng.normal(size=(int(rng.integers(4, 40)), 3)) for _ in range(20)]
    clouds.append(np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float))  # coplanar faces
    for pts in clouds:
        ref = trimesh.convex.convex_hull(pts)
        vertices, faces = convex_hull(pts)
        assert np.array_equal(vertices, ref.vertices) and np.array_equal(faces, ref.faces)
