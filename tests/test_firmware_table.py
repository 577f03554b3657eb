"""The README's firmware table is the one `firmware/report.py` makes from `firmware/measured.json`, the numbers
`./scripts/firmware` measured under QEMU."""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def check(readme: pathlib.Path) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, str(ROOT / "firmware" / "report.py"), "check", "--json"]
    command += [str(ROOT / "firmware" / "measured.json"), "--readme", str(readme)]
    return subprocess.run(command, capture_output=True, text=True, check=False)


def test_the_readme_firmware_table_is_the_measured_one() -> None:
    result = check(ROOT / "README.md")
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_drifted_number_fails_the_check(tmp_path: pathlib.Path) -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    begin = text.index("<!-- firmware-table:begin -->")
    row = text.index("| flash", begin)
    digit = next(i for i in range(row, len(text)) if text[i].isdigit())
    drifted = text[:digit] + str((int(text[digit]) + 1) % 10) + text[digit + 1 :]
    (tmp_path / "README.md").write_text(drifted, encoding="utf-8")
    result = check(tmp_path / "README.md")
    assert result.returncode == 1 and "differs from the measured numbers" in result.stdout
