"""The README's Python example runs as it is written."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from conftest import ROOT


def test_the_readme_example_runs(tmp_path):
    pytest.importorskip("trimesh")
    pytest.importorskip("tqdm")
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## Python") :]
    section = section[: section.index("\n## ", 1)]
    code = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(code) == 1, "one complete example"
    (tmp_path / "assets").symlink_to(ROOT / "assets")
    (tmp_path / "example.py").write_text(code[0])
    done = subprocess.run(
        [sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "table.seg").exists()
    # The command the README gives as the first thing to type.
    first = re.search(r'python -c "(.*?)"', section).group(1)
    done = subprocess.run(
        [sys.executable, "-c", first], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0 and done.stdout.strip() == "5", done.stderr
