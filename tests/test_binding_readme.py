"""The README's "Use from Python" example runs and prints the number the README shows."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).parent.parent / "README.md"


def test_use_from_python_prints_what_the_readme_says() -> None:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Use from Python") : text.index("## Use from Rust")]
    code = re.search(r"```python\n(.*?)```", section, re.S)
    shown = re.search(r"\nprints `([^`]+)`", section)
    assert code is not None and shown is not None
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        exec(compile(code.group(1), "README.md", "exec"), {"__name__": "readme"})
    assert out.getvalue().strip() == shown.group(1)
