"""Open3D interoperability: open3d.geometry.PointCloud objects as views (Debian python3-open3d)."""

import numpy as np
import pytest

import oe3d

o3d = pytest.importorskip(
    "open3d", reason="open3d is not importable: install Debian's python3-open3d "
                     "(scripts/setup --tests does)")

CATEGORIES = ["bowl", "fork", "mug"]


def read(path):
    cloud = o3d.io.read_point_cloud(str(path))
    assert len(cloud.points) > 0, f"open3d read nothing from {path}"
    return cloud


def test_an_open3d_cloud_is_the_same_view_as_its_file(restaurant20):
    path = restaurant20 / "mug" / "mug_3.pcd"
    from_file = oe3d.load_cloud(path)
    from_open3d = oe3d.Cloud.from_open3d(read(path))
    np.testing.assert_array_equal(from_open3d.points, from_file.points)
    # Open3D holds colours as byte / 255; they come back as the file's bytes.
    np.testing.assert_array_equal(from_open3d.colours, from_file.colours)
    a, b = oe3d.extract_features(read(path)), oe3d.extract_features(path)
    np.testing.assert_array_equal(a.spin_images, b.spin_images)
    np.testing.assert_array_equal(a.colour, b.colour)
    # A cloud made in Open3D from arrays, without colours.
    made = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(from_file.points,
                                                                         np.float64)))
    assert oe3d.Cloud.from_open3d(made).colours is None
    np.testing.assert_array_equal(oe3d.extract_features(made).spin_images, b.spin_images)


def test_teach_and_recognize_open3d_clouds_and_read_a_memory(tmp_path, restaurant20, small_set,
                                                            cli):
    teach = {c: [read(restaurant20 / c / f"{c}_{i}.pcd") for i in range(3)] for c in CATEGORIES}
    query_path = restaurant20 / "fork" / "fork_9.pcd"
    agent = oe3d.Agent("hybrid", pool=small_set, colour_weight=0.1)
    for category, clouds in teach.items():
        agent.teach(category, clouds)
    answer = agent.recognize(read(query_path))
    assert answer.to_dict() == agent.recognize(query_path).to_dict()

    path = tmp_path / "o3d.oe3d"
    with oe3d.Memory.create(path, "hybrid", pool=small_set, colour_weight=0.1) as memory:
        for category, clouds in teach.items():
            memory.teach(category, clouds)
    with oe3d.Memory(path) as memory:
        ours = memory.recognize(read(query_path)).to_dict()
    assert ours == answer.to_dict()
    theirs = cli.json("recognize", path, query_path)["results"][0]
    theirs.pop("view")
    assert theirs == ours
