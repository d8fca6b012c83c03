"""oe3d.Agent and oe3d.Memory through Python: keywords, answers, threads, errors."""

import sqlite3
import threading

import numpy as np
import pytest

import oe3d

CATEGORIES = ["bowl", "fork", "mug"]


@pytest.fixture(scope="module")
def views(restaurant20):
    """{category: [Features of views 0..5]} with the default parameters."""
    return {c: [oe3d.extract_features(restaurant20 / c / f"{c}_{i}.pcd") for i in range(6)]
            for c in CATEGORIES}


@pytest.fixture(scope="module")
def pool(views):
    return [v for c in CATEGORIES for v in views[c]]


def test_parameters_are_the_librarys_names_and_defaults(pool):
    defaults = oe3d.default_params()
    assert defaults["method"] == "hybrid" and defaults["shared_words"] == "90"
    agent = oe3d.Agent(pool=pool)
    assert agent.params == defaults and agent.method == "hybrid"
    agent = oe3d.Agent("bow", pool=pool, shared_words=np.int64(40), voxel_size=0.03,
                       bow_shared_half=True, distance="euclidean")
    params = agent.params
    assert (params["method"], params["shared_words"], params["voxel_size"]) == ("bow", "40", "0.03")
    assert (params["bow_shared_half"], params["distance"]) == ("true", "euclidean")
    # Every field of the library is a keyword, in its text form too (so renamed and new
    # fields follow), and the docstring lists each with its default.
    every = {name: text for name, text in defaults.items() if name != "method"}
    assert oe3d.Agent(pool=pool, **every).params == defaults
    for name, text in every.items():
        assert f"    {name} = {text}\n" in oe3d.Agent.__doc__


def test_unknown_keywords_and_bad_values_are_rejected(pool):
    with pytest.raises(TypeError, match="unexpected keyword argument 'shared_word'"):
        oe3d.Agent(pool=pool, shared_word=10)
    with pytest.raises(oe3d.InvalidArgument, match="shared_words") as caught:
        oe3d.Agent(pool=pool, shared_words=0)
    assert isinstance(caught.value, ValueError)
    with pytest.raises(oe3d.InvalidArgument, match="method"):
        oe3d.Agent("no-such-method", pool=pool)
    with pytest.raises(TypeError, match="topics: expected a number"):
        oe3d.Agent(pool=pool, topics=[70])
    with pytest.raises(oe3d.InvalidArgument):
        oe3d.Agent(pool=pool, alpha=float("nan"))


def test_teach_recognize_correct(views, pool):
    agent = oe3d.Agent(pool=pool)
    assert agent.recognize(views["mug"][0]).category == "unknown"
    for c in CATEGORIES:
        agent.teach(c, views[c][:3])
    assert agent.categories() == CATEGORIES
    assert agent.total_instances == 9 and agent.instance_count("fork") == 3
    answer = agent.recognize(views["fork"][4])
    assert answer.category in CATEGORIES
    assert [name for name, _ in answer.ranking] and answer.ranking[0] == (answer.category,
                                                                          answer.distance)
    assert sorted(name for name, _ in answer.ranking) == CATEGORIES
    distances = [d for _, d in answer.ranking]
    assert distances == sorted(distances)
    assert answer.to_dict()["ranking"][0] == {"category": answer.category,
                                              "distance": answer.distance}
    agent.correct(views["mug"][5], "mug")
    assert agent.instance_count("mug") == 4
    agent.rename("mug", "cup")
    agent.forget("bowl")
    assert agent.categories() == ["fork", "cup"]


def test_every_kind_of_view_gives_the_same_answer(restaurant20, views, pool):
    agent = oe3d.Agent(pool=pool)
    for c in CATEGORIES:
        agent.teach(c, views[c][:3])
    path = restaurant20 / "mug" / "mug_4.pcd"
    cloud = oe3d.load_cloud(path)
    answers = [agent.recognize(v) for v in
               (views["mug"][4], path, str(path), cloud, np.asarray(cloud.points, np.float64))]
    assert len({(a.category, a.distance) for a in answers}) == 1
    np.testing.assert_array_equal(agent.features(path).spin_images, views["mug"][4].spin_images)
    with pytest.raises(TypeError, match="a view is"):
        agent.recognize(42)


def test_recognize_runs_on_many_threads_at_once(views, pool):
    """The GIL is released: threads recognize together and get the sequential answers."""
    agent = oe3d.Agent(pool=pool)
    for c in CATEGORIES:
        agent.teach(c, views[c][:3])
    queries = [v for c in CATEGORIES for v in views[c][3:]]
    expected = [(a.category, a.distance) for a in map(agent.recognize, queries)]
    got = [None] * len(queries)

    def work(i):
        for _ in range(3):
            answer = agent.recognize(queries[i])
            got[i] = (answer.category, answer.distance)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(queries))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == expected


def test_bad_views_are_errors_and_teach_nothing(tmp_path, views, pool):
    agent = oe3d.Agent(pool=pool)
    agent.teach("mug", views["mug"][:2])
    few = np.random.default_rng(1).uniform(size=(5, 3))
    with pytest.raises(oe3d.InvalidInput, match="min_points"):
        agent.teach("bowl", [views["bowl"][0], few])
    with pytest.raises(oe3d.IoError, match="nothere.pcd"):
        agent.teach("bowl", [views["bowl"][0], tmp_path / "nothere.pcd"])
    assert agent.categories() == ["mug"] and agent.total_instances == 2


def test_memory_verbs_and_context_manager(tmp_path, restaurant20, views, pool):
    path = tmp_path / "kitchen.oe3d"
    with oe3d.Memory.create(path, "hybrid", pool=pool, specific_words=40) as memory:
        taught = memory.teach("mug", [restaurant20 / "mug" / f"mug_{i}.pcd" for i in range(3)])
        assert taught["created"] and taught["category_instances"] == 3
        assert len(taught["instance_ids"]) == 3
        memory.teach("fork", views["fork"][:3])
        assert memory.categories() == ["mug", "fork"] and memory.mode == "w"
        assert memory.params["specific_words"] == "40"
        sources = [i["source"] for i in memory.instances("mug")]
        assert sources == [str(restaurant20 / "mug" / f"mug_{i}.pcd") for i in range(3)]
        assert memory.instances("fork")[0]["source"] == ""
        answer = memory.recognize(views["fork"][4])
        result = memory.correct(views["bowl"][0], "bowl")
        assert result["created"] and memory.instance_count("bowl") == 1
    assert memory.closed
    with pytest.raises(ValueError, match="closed"):
        memory.categories()
    with oe3d.Memory(path) as reader:
        assert reader.mode == "r"
        again = reader.recognize(views["fork"][4])
        assert reader.info()["categories"] == 3
        with pytest.raises(oe3d.Error):
            reader.teach("spoon", views["mug"][0])  # a read-only memory changes nothing
    with pytest.raises(oe3d.InvalidInput, match="exists"):
        oe3d.Memory.create(path, pool=pool)
    assert (again.category, again.distance) != ("unknown", 0.0)
    del answer


def test_memory_errors(tmp_path, pool):
    with pytest.raises(oe3d.IoError) as caught:
        oe3d.Memory(tmp_path / "none.oe3d")
    assert isinstance(caught.value, OSError)
    fake = tmp_path / "fake.oe3d"
    fake.write_bytes(b"not a memory at all" * 10)
    with pytest.raises(oe3d.FormatError, match="fake.oe3d") as caught:
        oe3d.Memory(fake)
    assert isinstance(caught.value, ValueError)
    assert fake.read_bytes() == b"not a memory at all" * 10
    oe3d.Memory.create(tmp_path / "m.oe3d", pool=pool).close()
    with pytest.raises(oe3d.InvalidArgument, match="mode"):
        oe3d.Memory(tmp_path / "m.oe3d", "x")
    with pytest.raises(oe3d.InvalidArgument, match="timeout"):
        oe3d.Memory(tmp_path / "m.oe3d", timeout=-1)


def test_a_busy_memory_is_a_distinct_exception(tmp_path, views, pool):
    path = tmp_path / "busy.oe3d"
    oe3d.Memory.create(path, pool=pool).close()
    holder = sqlite3.connect(path, isolation_level=None)
    holder.execute("BEGIN IMMEDIATE")  # another writer holds the write lock
    try:
        with oe3d.Memory(path, "w", timeout=0.2) as memory:
            with pytest.raises(oe3d.BusyError) as caught:
                memory.teach("mug", views["mug"][0])
            assert isinstance(caught.value, TimeoutError)
            assert not isinstance(caught.value, ValueError)
    finally:
        holder.execute("ROLLBACK")
        holder.close()
    with oe3d.Memory(path, "w") as memory:
        assert memory.teach("mug", views["mug"][0])["category_instances"] == 1
