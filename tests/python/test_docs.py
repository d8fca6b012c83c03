"""docs/python.md's complete script and the Open3D example run as written."""

import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR, data_root


def run(args, tmp_path, **env):
    environment = dict(os.environ, OE3D_DATA_DIR=str(data_root()), **env)
    result = subprocess.run([sys.executable, *args], cwd=tmp_path, env=environment,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_the_script_in_docs_python_md_runs(tmp_path, restaurant20):
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 1, "docs/python.md should hold one complete ```python script"
    (tmp_path / "script.py").write_text(blocks[0])
    out = run(["script.py"], tmp_path)
    assert "categories: ['bowl', 'fork', 'mug'] instances: 9" in out
    assert re.search(r"^bow: [01]\.\d{3} ± 0\.\d{3} over 3 folds$", out, flags=re.M)
    assert re.search(r"^hybrid: [01]\.\d{3} ± 0\.\d{3} over 3 folds$", out, flags=re.M)


def test_the_open3d_example_runs(tmp_path, restaurant20):
    import pytest
    pytest.importorskip("open3d", reason="open3d is not importable: install Debian's "
                                         "python3-open3d (scripts/setup --tests does)")
    out = run([str(SOURCE_DIR / "examples" / "python" / "open3d_teach.py"), str(restaurant20)],
              tmp_path)
    assert "taught mug: 3 instances" in out
    assert re.search(r"^memory: \d+ instances of \['bowl', 'fork', 'mug'\]$", out, flags=re.M)
    assert re.search(r"^mug_30: \w+ \[", out, flags=re.M)
