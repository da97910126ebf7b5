"""The README's Python example runs as written, from the project's root."""

import os
import re

from conftest import ROOT


def test_the_readme_example_runs(capsys):
    readme = (ROOT / "README.md").read_text()
    section = readme.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile(blocks[0], "README.md (Python)", "exec"), {})
    finally:
        os.chdir(here)
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == "clear 4.161"
    assert printed[1].startswith("True True ")
    assert (ROOT / "out" / "python" / "trajectory.json").is_file()
