"""The virtual depth camera from Python: oe3d.DepthCamera, render_view, sample_viewpoints; the
same views as the C++ library and `oe3d render`, and the errors."""

import json

import numpy as np
import pytest

import oe3d

FOCAL = 570.3


def cube(side=0.1):
    """A cube of `side` metres resting on the table, centred over the origin: (vertices, faces)."""
    h = side / 2
    vertices = np.array([[x, y, z] for z in (0, side) for y in (-h, h) for x in (-h, h)])
    quads = [(4, 5, 7, 6), (0, 2, 3, 1), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    faces = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    return vertices, faces


def test_a_cube_from_above_is_the_hand_computed_top_face():
    # 1 m above the top face: columns 292..348 and rows 212..268 have their centres on it
    # (u = 320 + 570.3 x, x in [-0.05, 0.05]); world +y is up in the image.
    vertices, faces = cube()
    colours = np.zeros((len(faces), 3), dtype=np.uint8)
    colours[:2] = (200, 30, 30)  # the top face
    camera = oe3d.DepthCamera((vertices, faces, colours), noise=False)
    assert camera.triangles == 12
    view, pixels = camera.render((0, 0, 1.1), pixels=True)
    rows, cols = np.mgrid[212:269, 292:349]
    np.testing.assert_array_equal(pixels, (rows * 640 + cols).ravel())
    expected = np.stack([(cols - 320) / FOCAL, -(rows - 240) / FOCAL, np.full(rows.shape, 0.1)],
                        axis=-1).reshape(-1, 3)
    np.testing.assert_allclose(view.points, expected, atol=1e-6)
    assert (view.colours == (200, 30, 30)).all()
    np.testing.assert_allclose(view.sensor_origin, (0, 0, 1.1), atol=1e-6)


def test_the_same_seed_gives_the_same_arrays_on_any_thread_count():
    vertices, faces = cube()
    camera = oe3d.DepthCamera((vertices, faces))
    eyes = oe3d.sample_viewpoints(6, 3, target=camera.centre)
    a = camera.render(eyes[0], camera.centre, seed=7)
    b = camera.render(eyes[0], camera.centre, seed=7)
    c = camera.render(eyes[0], camera.centre, seed=8)
    assert len(a) > 1000
    np.testing.assert_array_equal(a.points, b.points)
    assert len(a) != len(c) or not np.array_equal(a.points, c.points)
    seeds = [11, 12, 13, 14, 15, 16]
    one = camera.render_views(eyes, seeds=seeds, threads=1)
    two = camera.render_views(eyes, seeds=seeds, threads=2)
    for i, (x, y) in enumerate(zip(one, two)):
        np.testing.assert_array_equal(x.points, y.points)
        np.testing.assert_array_equal(x.colours, y.colours)
        np.testing.assert_array_equal(x.points, camera.render(eyes[i], camera.centre, seeds[i]).points)
    single = oe3d.render_view((vertices, faces), eyes[0], camera.centre, seed=7)
    np.testing.assert_array_equal(single.points, a.points)


def test_noise_parameters_and_an_ideal_camera():
    vertices, faces = cube()
    ideal = oe3d.render_view((vertices, faces), (0, 0, 1.1), noise=False)
    assert len(ideal) == 57 * 57
    # Axial noise only (no lateral offsets, no quantisation): the same pixels, depths spread by
    # Nguyen et al.'s sigma_z(1 m) = 1.884 mm (3249 depths: within 10%).
    axial = oe3d.render_view((vertices, faces), (0, 0, 1.1), seed=1, pixels=True,
                             noise={"lateral_base": 0.0, "lateral_angle": 0.0,
                                    "disparity_step": 0.0})
    view, pixels = axial
    assert len(view) == len(ideal)
    depth = 1.1 - view.points[:, 2].astype(np.float64)
    assert abs(depth.std() - (0.0012 + 0.0019 * 0.36)) < 0.1 * 0.001884
    # Too near for the Kinect (0.4 m): nothing; an ideal camera has no range limit.
    assert len(oe3d.render_view((vertices, faces), (0, 0, 0.45), seed=1)) == 0
    assert len(oe3d.render_view((vertices, faces), (0, 0, 0.45), noise=False)) > 10000
    with pytest.raises(TypeError, match="unknown parameter 'sigma'"):
        oe3d.DepthCamera((vertices, faces), noise={"sigma": 1.0})
    with pytest.raises(oe3d.InvalidArgument, match="dropout"):
        oe3d.DepthCamera((vertices, faces), noise={"dropout_start_deg": 89.0,
                                                   "dropout_end_deg": 80.0})


def test_sample_viewpoints_stay_in_their_range():
    eyes = oe3d.sample_viewpoints(500, 4, target=(0, 0, 0.1), elevation=(20, 40),
                                  distance=(0.8, 1.0))
    assert eyes.shape == (500, 3) and eyes.dtype == np.float64
    offset = eyes - (0, 0, 0.1)
    distance = np.linalg.norm(offset, axis=1)
    elevation = np.degrees(np.arcsin(offset[:, 2] / distance))
    assert distance.min() >= 0.8 - 1e-12 and distance.max() <= 1.0 + 1e-12
    assert elevation.min() >= 20 - 1e-9 and elevation.max() <= 40 + 1e-9
    np.testing.assert_array_equal(eyes[:5], oe3d.sample_viewpoints(5, 4, target=(0, 0, 0.1),
                                                                   elevation=(20, 40),
                                                                   distance=(0.8, 1.0)))
    with pytest.raises(oe3d.InvalidArgument, match="elevation"):
        oe3d.sample_viewpoints(3, 1, elevation=(0, 40))


def test_a_rendered_view_is_a_view_for_the_feature_pipeline(tmp_path):
    vertices, faces = cube()
    view = oe3d.render_view((vertices, faces), (0.3, -0.6, 0.5), (0, 0, 0.05), seed=2)
    features = oe3d.extract_features(view)
    assert len(features) > 5
    np.testing.assert_allclose(features.spin_images.sum(axis=1), 1.0, atol=1e-4)
    view.save(tmp_path / "view.pcd")
    loaded = oe3d.load_cloud(tmp_path / "view.pcd")
    np.testing.assert_array_equal(loaded.points, view.points)
    np.testing.assert_array_equal(oe3d.extract_features(loaded).spin_images, features.spin_images)


def test_the_same_views_as_oe3d_render(cli, tmp_path):
    (tmp_path / "box.mtl").write_text("newmtl green\nKd 0.1 0.7 0.2\n")
    # A 4 x 6 x 8 cm box, y up, in centimetres.
    lines = ["mtllib box.mtl"]
    lines += [f"v {x} {y} {z}" for z in (0, 6) for y in (0, 8) for x in (0, 4)]
    lines += ["usemtl green", "f 1 3 4 2", "f 5 6 8 7", "f 1 2 6 5", "f 3 7 8 4", "f 1 5 7 3",
              "f 2 4 8 6"]
    mesh = tmp_path / "box.obj"
    mesh.write_text("\n".join(lines) + "\n")
    out = tmp_path / "views"
    cli("render", mesh, "--out", out, "--views", "4", "--seed", "9", "--scale", "0.01", "--up", "y")
    manifest = json.loads((out / "box_views.json").read_text())
    camera = oe3d.DepthCamera(mesh, scale=0.01, up="y")
    np.testing.assert_allclose(manifest["size"], (0.04, 0.06, 0.08), atol=1e-6)  # z-up now
    for view in manifest["views"]:
        ours = camera.render(view["eye"], view["target"], view["seed"])
        assert len(ours) == view["points"] > 0
        theirs = oe3d.load_cloud(out / view["file"])
        np.testing.assert_array_equal(ours.points, theirs.points)
        np.testing.assert_array_equal(ours.colours, theirs.colours)
        assert (theirs.colours == theirs.colours[0]).all()  # one material
        assert theirs.colours[0, 1] > 150 > theirs.colours[0, 0]  # green


def test_bad_meshes_and_viewpoints_are_clear_errors(tmp_path):
    vertices, faces = cube()
    camera = oe3d.DepthCamera((vertices, faces))
    with pytest.raises(oe3d.InvalidArgument, match="above the table"):
        camera.render((0, -1, -0.2))
    with pytest.raises(oe3d.InvalidArgument, match="on the target"):
        camera.render((0, 0, 0.5), (0, 0, 0.5))
    with pytest.raises(oe3d.InvalidInput, match="face 3 has vertex 8 of 8"):
        bad = faces.copy()
        bad[3, 1] = 8
        oe3d.DepthCamera((vertices, bad))
    with pytest.raises(oe3d.InvalidInput, match="face 0 has vertex -1"):
        bad = faces.copy()
        bad[0, 0] = -1
        oe3d.DepthCamera((vertices, bad))
    with pytest.raises(TypeError, match="faces: expected integers"):
        oe3d.DepthCamera((vertices, faces.astype(np.float32)))
    with pytest.raises(oe3d.InvalidInput, match=r"vertices: expected shape \(V, 3\)"):
        oe3d.DepthCamera((vertices[:, :2], faces))
    with pytest.raises(TypeError, match="mesh: expected"):
        oe3d.DepthCamera(42)
    with pytest.raises(oe3d.IoError, match="missing.obj"):
        oe3d.DepthCamera(tmp_path / "missing.obj")
    with pytest.raises(oe3d.InvalidArgument, match="width"):
        oe3d.DepthCamera((vertices, faces), width=0)
    with pytest.raises(oe3d.InvalidArgument, match="scale"):
        oe3d.DepthCamera((vertices, faces), scale=-1.0)
