"""The example of docs/python.md runs headless and is shown there verbatim."""
import importlib.util
import os
import subprocess
import sys

SOURCE = os.environ.get("SONARMAP_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(SOURCE, "python", "examples", "map_dataset.py")


def test_docs_show_the_example_verbatim():
    with open(SCRIPT) as f:
        script = f.read()
    with open(os.path.join(SOURCE, "docs", "python.md")) as f:
        docs = f.read()
    assert "```python\n" + script + "```" in docs


def test_example_runs(lakebed, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, SCRIPT, lakebed, "--out", str(tmp_path)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert "occupied" in r.stdout and "first occupied voxel at" in r.stdout
    assert os.path.getsize(tmp_path / "map.vdb") > 0
    if importlib.util.find_spec("matplotlib") is None:
        assert "matplotlib is not installed" in r.stdout
    else:
        with open(tmp_path / "slice.png", "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
