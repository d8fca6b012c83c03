"""Shared fixtures of the Python suite (run by ctest as oe3d_python_tests, or directly:
PYTHONPATH=build/python OE3D_CLI=build/apps/oe3d/oe3d python3 -m pytest tests/python).

Data comes from OE3D_DATA_DIR, else ../shared/data beside the source tree, as for the C++
tests: a missing path is a skip naming it, or a failure when OE3D_REQUIRE_DATA=1 (CI).
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("OE3D_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def data_root():
    """OE3D_DATA_DIR, else ../shared/data beside the source tree."""
    if os.environ.get("OE3D_DATA_DIR"):
        return Path(os.environ["OE3D_DATA_DIR"])
    return SOURCE_DIR.parent / "shared" / "data"


def need_data(relative):
    """The path of `relative` under the data root, or a skip (a failure in CI) naming it."""
    path = data_root() / relative
    if path.exists():
        return path
    if os.environ.get("OE3D_REQUIRE_DATA") == "1":
        pytest.fail(f"OE3D_REQUIRE_DATA=1 but data is missing: {path}")
    pytest.skip(f"data not found: {path} (set OE3D_DATA_DIR)")


@pytest.fixture(scope="session")
def restaurant20():
    """The restaurant20 dataset folder."""
    return need_data("restaurant20")


@pytest.fixture(scope="session")
def cli():
    """A function running the oe3d program: cli(*args) -> CompletedProcess (text)."""
    program = os.environ.get("OE3D_CLI")
    if not program:
        candidate = SOURCE_DIR / "build" / "apps" / "oe3d" / "oe3d"
        program = str(candidate) if candidate.exists() else None
    if not program or not Path(program).exists():
        if os.environ.get("OE3D_REQUIRE_DATA") == "1":
            pytest.fail("the oe3d program is not built (set OE3D_CLI)")
        pytest.skip("the oe3d program is not built (set OE3D_CLI)")

    def run(*args, check=True):
        result = subprocess.run([program, *map(str, args)], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"oe3d {' '.join(map(str, args))} exited "
                                 f"{result.returncode}: {result.stderr.strip()}")
        return result

    def run_json(*args):
        return json.loads(run(*args, "--json").stdout)

    run.json = run_json
    return run


def subset(restaurant20, root, categories, views):
    """A small dataset folder of symbolic links: `views` first views of each category."""
    for category in categories:
        (root / category).mkdir(parents=True)
        for i in range(views):
            name = f"{category}_{i}.pcd"
            (root / category / name).symlink_to(restaurant20 / category / name)
    return root


@pytest.fixture(scope="session")
def small_set(restaurant20, tmp_path_factory):
    """bowl, fork, mug: 12 views each, as links to restaurant20 (never written beside it)."""
    return subset(restaurant20, tmp_path_factory.mktemp("small") / "set",
                  ["bowl", "fork", "mug"], 12)
