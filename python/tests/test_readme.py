"""The README's Python examples run as written and print what it shows."""

from __future__ import annotations

import contextlib
import io
import os
import re
import warnings

import pytest

from conftest import REPO


def python_section_blocks():
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## Python\n"):]
    section = section[: section.index("\n## ", 1)]
    # Each ```python block and the ```text block right after it, if any.
    return re.findall(r"```python\n(.*?)```\n(?:\n```text\n(.*?)```)?", section, re.S)


def test_the_readme_has_the_install_command_first():
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## Python\n"):]
    assert section.split("```")[1].strip() == "sh\npip install ./python"


@pytest.mark.parametrize("index", [0, 1])
def test_readme_example_runs_and_prints_what_it_shows(index):
    blocks = python_section_blocks()
    assert len(blocks) == 2, "the worked example and the Dask example"
    code, shown = blocks[index]
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(REPO)
    try:
        with contextlib.redirect_stdout(out), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            exec(compile(code, f"README.md Python block {index}", "exec"), {})
    finally:
        os.chdir(cwd)
    assert out.getvalue() == (shown or "")
