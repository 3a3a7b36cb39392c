"""The README's two set-up commands stay true: CI runs exactly the README's test command."""
from __future__ import annotations

import re

from core.paths import PROJECT_ROOT


def _sh_blocks(text: str) -> list[str]:
    return [b.strip() for b in re.findall(r"```sh\n(.*?)```", text, re.S)]


def test_ci_runs_the_readme_test_command():
    readme = (PROJECT_ROOT / "README.md").read_text(encoding="utf-8")
    blocks = _sh_blocks(readme)
    assert len(blocks) >= 2, "README needs the install-and-start and the test commands"
    ci_lines = (PROJECT_ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert blocks[1] in ci_lines


def test_readme_first_command_starts_the_studio():
    readme = (PROJECT_ROOT / "README.md").read_text(encoding="utf-8")
    assert _sh_blocks(readme)[0].endswith("showface-studio")
