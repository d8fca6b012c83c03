"""oe3d.evaluate: the same result dictionaries as the command line's result files."""

import json

import pytest

import oe3d

TIMES = {"seconds", "total_seconds"}


def without_times(value):
    """A result with every wall time removed (they differ from run to run)."""
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items()
                if k not in TIMES and k != "run_seconds"}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


def test_crossval_returns_the_cli_result_file(tmp_path, small_set, cli):
    ours = oe3d.evaluate.crossval(small_set, ["bow", "hybrid"], folds=3, seed=2, cache=False,
                                  shared_words=40)
    cli("evaluate", "crossval", small_set, "--methods", "bow,hybrid", "--folds", "3", "--seed",
        "2", "--no-cache", "--shared-words", "40", "--out", tmp_path / "cv.json")
    theirs = json.loads((tmp_path / "cv.json").read_text())
    assert ours["format_version"] == theirs["format_version"] == 1
    assert [r["method"] for r in ours["results"]] == ["bow", "hybrid"]
    assert without_times(ours) == without_times(theirs)
    first = ours["results"][0]
    assert first["kind"] == "crossval" and len(first["folds"]) == 3
    assert 0.0 <= first["accuracy"]["mean"] <= 1.0


def test_open_ended_returns_the_cli_result_file(tmp_path, small_set, cli):
    ours = oe3d.evaluate.open_ended(small_set, "bow", runs=2, seed=3, cache=tmp_path / "cache")
    cli("evaluate", "open-ended", small_set, "--method", "bow", "--runs", "2", "--seed", "3",
        "--cache", tmp_path / "cache", "--out", tmp_path / "oe.json")
    theirs = json.loads((tmp_path / "oe.json").read_text())
    assert ours["results"][0]["kind"] == "open-ended"
    # Python computed the features, the CLI found them in the same cache.
    ours["results"][0].pop("features")
    theirs["results"][0].pop("features")
    assert without_times(ours) == without_times(theirs)


def test_crossval_of_views_given_from_python(restaurant20, small_set):
    # Each category's views in the dataset's natural order (mug_2 before mug_10): the same views.
    views = {c: [oe3d.load_cloud(p) for p in sorted((small_set / c).iterdir(),
                                                    key=lambda p: int(p.stem.rsplit("_", 1)[1]))]
             for c in ("mug", "bowl", "fork")}
    steps = []
    from_python = oe3d.evaluate.crossval(views, "bow", folds=3, progress=steps.append)
    from_folder = oe3d.evaluate.crossval(small_set, "bow", folds=3, cache=False)
    a, b = from_python["results"][0], from_folder["results"][0]
    assert a["dataset"] == "<python>" and a["views"] == 36
    # The mapping's categories are sorted as a dataset's: the same folds, the same answers.
    assert without_times(a["folds"]) == without_times(b["folds"])
    assert sorted(s["index"] for s in steps) == [0, 1, 2]
    assert {s["unit"] for s in steps} == {"fold"} and steps[-1]["done"] == 3


def test_evaluation_errors(small_set):
    # The evaluation's seed seeds the methods too (as the command line's --seed).
    with pytest.raises(TypeError, match="unexpected keyword argument 'method_seed'"):
        oe3d.evaluate.crossval(small_set, folds=3, cache=False, method_seed=1)
    with pytest.raises(oe3d.InvalidArgument, match="split"):
        oe3d.evaluate.crossval(small_set, split="objects", cache=False)
    with pytest.raises(oe3d.InvalidInput, match="instance"):
        oe3d.evaluate.crossval(small_set, "bow", split="instance", folds=2, cache=False)
    with pytest.raises(oe3d.InvalidArgument, match="method"):
        oe3d.evaluate.open_ended(small_set, "nope", cache=False)
