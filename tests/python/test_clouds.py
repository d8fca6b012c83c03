"""Clouds and features from arrays and files: the readers' rules and errors, zero-copy views."""

import numpy as np
import pytest

import oe3d


def box_points(n=400, seed=0):
    """n points on the surface of a 10 cm box: enough structure for keypoints and normals."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(-0.05, 0.05, size=(n, 3))
    axis = rng.integers(0, 3, size=n)
    side = rng.choice([-0.05, 0.05], size=n)
    points[np.arange(n), axis] = side
    return points


def test_cloud_from_float64_and_float32_arrays():
    points = box_points()
    for dtype in (np.float64, np.float32):
        cloud = oe3d.Cloud(points.astype(dtype))
        assert len(cloud) == len(points)
        assert cloud.points.dtype == np.float32
        np.testing.assert_array_equal(cloud.points, points.astype(np.float32))
        assert cloud.colours is None
        assert cloud.height == 1


def test_non_contiguous_arrays_are_read_by_their_strides():
    points = np.asfortranarray(box_points())
    np.testing.assert_array_equal(oe3d.Cloud(points).points, points.astype(np.float32))
    wide = np.zeros((len(points), 6))
    wide[:, ::2] = points
    np.testing.assert_array_equal(oe3d.Cloud(wide[:, ::2]).points, points.astype(np.float32))


def test_non_finite_points_are_dropped_with_their_colours_as_the_readers_do():
    points = box_points(10)
    points[3] = [np.nan, 0, 0]
    points[7] = [0, np.inf, 0]
    colours = np.arange(30, dtype=np.uint8).reshape(10, 3)
    cloud = oe3d.Cloud(points, colours)
    keep = [i for i in range(10) if i not in (3, 7)]
    assert len(cloud) == 8
    np.testing.assert_array_equal(cloud.points, points[keep].astype(np.float32))
    np.testing.assert_array_equal(cloud.colours, colours[keep])
    # A double beyond float range becomes infinite as a float: dropped too.
    assert len(oe3d.Cloud(np.array([[1e300, 0.0, 0.0], [0.0, 0.0, 0.0]]))) == 1


def test_wrong_shapes_are_value_errors_naming_the_array():
    for bad in (np.zeros((10, 2)), np.zeros(30), np.zeros((2, 3, 3))):
        with pytest.raises(oe3d.InvalidInput, match=r"points: shape .*expected \(N, 3\)"):
            oe3d.Cloud(bad)
    with pytest.raises(ValueError, match="colours: shape"):
        oe3d.Cloud(box_points(10), np.zeros((9, 3), dtype=np.uint8))


def test_wrong_dtypes_are_type_errors():
    with pytest.raises(TypeError, match="points: dtype int64; expected float32 or float64"):
        oe3d.Cloud(np.zeros((10, 3), dtype=np.int64))
    with pytest.raises(TypeError, match="colours: dtype float64; expected uint8"):
        oe3d.Cloud(box_points(10), np.zeros((10, 3)))
    with pytest.raises(TypeError):
        oe3d.Cloud("not an array")


def test_nan_only_points_make_an_empty_cloud_that_the_pipeline_rejects():
    nan = np.full((50, 3), np.nan)
    cloud = oe3d.Cloud(nan)
    assert len(cloud) == 0
    with pytest.raises(oe3d.InvalidInput, match="min_points") as caught:
        oe3d.extract_features(cloud)
    assert isinstance(caught.value, ValueError)
    with pytest.raises(oe3d.InvalidInput):
        oe3d.extract_features(nan)  # an array is a view too


def test_features_are_read_only_views_without_copies():
    features = oe3d.extract_features(box_points(2000))
    spins = features.spin_images
    assert spins.dtype == np.float32 and spins.shape[1] == 153
    assert spins.shape[0] == features.keypoints.shape[0] == len(features) > 0
    assert not spins.flags.writeable and not spins.flags.owndata
    # Two reads are the same memory (the library's matrix), not two copies.
    assert np.shares_memory(spins, features.spin_images)
    assert spins.base is not None
    np.testing.assert_allclose(spins.sum(axis=1)[spins.sum(axis=1) > 0], 1.0, rtol=1e-5)
    assert features.colour is None and features.esf is None
    points = box_points(2000)
    centre = points.astype(np.float64).mean(axis=0)
    radius = np.linalg.norm(points - centre, axis=1).max()
    assert features.radius == pytest.approx(radius, rel=1e-5)  # the size channel's radius
    with pytest.raises(ValueError):
        spins[0, 0] = 1.0
    # The view keeps the features alive after the last reference to them is gone.
    del features
    assert np.isfinite(spins).all()


def test_colour_histogram_from_uint8_colours():
    points = box_points(2000)
    colours = np.tile(np.array([[200, 30, 30]], dtype=np.uint8), (len(points), 1))
    features = oe3d.extract_features(oe3d.Cloud(points, colours))
    assert features.colour.shape == (72,)
    assert features.colour.sum() == pytest.approx(1.0)


def test_feature_parameters_by_keyword():
    points = box_points(2000)
    small = oe3d.extract_features(points, image_width=4)
    assert small.spin_images.shape[1] == (4 + 1) * (2 * 4 + 1)
    with pytest.raises(TypeError, match="unexpected keyword argument 'topics'"):
        oe3d.extract_features(points, topics=5)  # a method's parameter, not the features'
    with pytest.raises(oe3d.InvalidArgument, match="voxel_size"):
        oe3d.extract_features(points, voxel_size=0.0)


def test_load_cloud_and_bad_files(tmp_path, restaurant20):
    cloud = oe3d.load_cloud(restaurant20 / "mug" / "mug_0.pcd")
    assert len(cloud) > 100 and cloud.colours is not None
    with pytest.raises(oe3d.IoError, match="missing.pcd") as caught:
        oe3d.load_cloud(tmp_path / "missing.pcd")
    assert isinstance(caught.value, OSError)
    garbage = tmp_path / "garbage.pcd"
    garbage.write_bytes(b"this is not a point cloud\n")
    with pytest.raises(oe3d.FormatError, match="garbage.pcd") as caught:
        oe3d.load_cloud(garbage)
    assert isinstance(caught.value, ValueError)
    truncated = tmp_path / "truncated.pcd"
    truncated.write_bytes((restaurant20 / "mug" / "mug_0.pcd").read_bytes()[:600])
    with pytest.raises(ValueError, match="truncated.pcd"):
        oe3d.load_cloud(truncated)
    text = tmp_path / "view.txt"
    text.write_text("1 2 3\n")
    with pytest.raises(oe3d.InvalidInput, match="view.txt"):
        oe3d.load_cloud(text)


def test_save_reads_back_exactly(tmp_path):
    points = box_points(100).astype(np.float32)
    colours = np.arange(300, dtype=np.uint16).reshape(100, 3).astype(np.uint8)
    for encoding in ("ascii", "binary", "binary_compressed"):
        path = tmp_path / f"{encoding}.pcd"
        oe3d.Cloud(points, colours).save(path, encoding=encoding)
        back = oe3d.load_cloud(path)
        np.testing.assert_array_equal(back.points, points)
        np.testing.assert_array_equal(back.colours, colours)
    with pytest.raises(oe3d.InvalidArgument, match="encoding"):
        oe3d.Cloud(points).save(tmp_path / "x.pcd", encoding="zip")
