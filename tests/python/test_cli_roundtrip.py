"""The same views through Python and through the oe3d program: the same spin images, the same
answers, and memories that each side reads from the other."""

import csv

import numpy as np
import pytest

import oe3d


def read_features_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    values = np.array(rows[1:], dtype=np.float64).astype(np.float32)
    return values[:, :3], values[:, 3:]


@pytest.mark.parametrize("args", [{}, {"image_width": 5, "voxel_size": 0.015}])
def test_the_same_spin_images_as_the_cli(tmp_path, restaurant20, cli, args):
    view = restaurant20 / "cup" / "cup_7.pcd"
    options = []
    for name, value in args.items():
        options += ["--" + name.replace("_", "-"), str(value)]
    cli("features", view, "--out", tmp_path / "f.csv", *options)
    keypoints, spin_images = read_features_csv(tmp_path / "f.csv")
    features = oe3d.extract_features(view, **args)
    # %.9g prints every float exactly: bit-for-bit equality.
    np.testing.assert_array_equal(features.keypoints, keypoints)
    np.testing.assert_array_equal(features.spin_images, spin_images)
    # From arrays (as another program would hold the view) too.
    cloud = oe3d.load_cloud(view)
    again = oe3d.extract_features(np.array(cloud.points, dtype=np.float64), **args)
    np.testing.assert_array_equal(again.spin_images, spin_images)


def taught_views(restaurant20, categories, first, count):
    return {c: [restaurant20 / c / f"{c}_{i}.pcd" for i in range(first, first + count)]
            for c in categories}


def test_a_memory_taught_from_python_is_read_by_the_cli_and_back(tmp_path, small_set,
                                                                 restaurant20, cli):
    path = tmp_path / "py.oe3d"
    teach = taught_views(restaurant20, ["bowl", "fork", "mug"], 0, 3)
    queries = [restaurant20 / c / f"{c}_{i}.pcd" for c in ("bowl", "fork", "mug")
               for i in (8, 9)]
    with oe3d.Memory.create(path, "hybrid", pool=small_set) as memory:
        for category, files in teach.items():
            memory.teach(category, files)
        python_answers = [memory.recognize(q).to_dict() for q in queries]

    # The CLI reads what Python wrote: same categories, same sources, same answers.
    listed = cli.json("categories", path)["categories"]
    assert listed == [{"name": c, "instances": 3} for c in teach]
    info = cli.json("info", path)
    assert info["pool"] == str(small_set) and info["params"] == oe3d.default_params()
    cli_answers = cli.json("recognize", path, *queries)["results"]
    for ours, theirs in zip(python_answers, cli_answers):
        theirs.pop("view")
        assert ours == theirs  # category, distance and ranking, to the last bit

    # The CLI teaches and corrects; Python reads it back, in the same object (refresh).
    with oe3d.Memory(path, "r") as reader:
        assert reader.categories() == ["bowl", "fork", "mug"]
        cli("teach", path, "--category", "spoon", *[restaurant20 / "spoon" / f"spoon_{i}.pcd"
                                                     for i in range(3)])
        assert reader.refresh()
        assert reader.categories() == ["bowl", "fork", "mug", "spoon"]
        spoon = restaurant20 / "spoon" / "spoon_10.pcd"
        ours = reader.recognize(spoon).to_dict()
        theirs = cli.json("recognize", path, spoon)["results"][0]
        theirs.pop("view")
        assert ours == theirs
        sources = [i["source"] for i in reader.instances("spoon")]
        assert sources == [str(restaurant20 / "spoon" / f"spoon_{i}.pcd") for i in range(3)]


def test_a_memory_made_by_the_cli_is_taught_from_python(tmp_path, small_set, restaurant20, cli):
    path = tmp_path / "cli.oe3d"
    cli("init", path, "--method", "bow", "--pool", small_set, "--shared-words", "50")
    cli("teach", path, "--category", "mug", *taught_views(restaurant20, ["mug"], 0, 3)["mug"])
    with oe3d.Memory(path, "w") as memory:
        assert memory.params["method"] == "bow" and memory.params["shared_words"] == "50"
        # Python describes views with the memory's parameters.
        memory.teach("fork", [oe3d.load_cloud(p) for p in
                              taught_views(restaurant20, ["fork"], 0, 3)["fork"]])
        query = restaurant20 / "fork" / "fork_11.pcd"
        ours = memory.recognize(query).to_dict()
    theirs = cli.json("recognize", path, query)["results"][0]
    theirs.pop("view")
    assert ours == theirs
    assert cli.json("categories", path)["categories"][1] == {"name": "fork", "instances": 3}


def test_a_python_agent_answers_as_a_cli_memory(tmp_path, small_set, restaurant20, cli):
    """An in-memory agent with the same pool and views as a memory gives the same answers."""
    path = tmp_path / "same.oe3d"
    teach = taught_views(restaurant20, ["bowl", "fork", "mug"], 0, 3)
    cli("init", path, "--method", "hybrid", "--pool", small_set)
    for category, files in teach.items():
        cli("teach", path, "--category", category, *files)
    agent = oe3d.Agent("hybrid", pool=small_set)
    for category, files in teach.items():
        agent.teach(category, files)
    query = restaurant20 / "mug" / "mug_10.pcd"
    theirs = cli.json("recognize", path, query)["results"][0]
    theirs.pop("view")
    assert agent.recognize(query).to_dict() == theirs
