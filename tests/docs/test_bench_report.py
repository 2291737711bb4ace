"""bench/report.py: each bench script replaces its own section of docs/benchmarks.md, dated and
naming the host, and leaves the rest of the page as it was."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import report  # noqa: E402  (bench/ is scripts, not a package)

PAGE = f"""# Benchmarks

## Latest runs

<!-- bench:other -->
### Someone else's
kept as it is
<!-- /bench:other -->

{report.END}

## Earlier runs

by hand
"""


def run(page: Path, key: str, value: str) -> None:
    r = report.Report(key, f"The {key} bench", page=page)
    r.note("one line before the table")
    r.table("figure", "ms")
    r.row("a | b", value)
    r.note("target: met")
    r.save()


def test_a_script_adds_its_section_then_replaces_only_it(tmp_path, capsys):
    page = tmp_path / "benchmarks.md"
    page.write_text(PAGE)
    run(page, "mine", "1.5")
    first = page.read_text()
    assert first.index("<!-- bench:mine -->") < first.index(report.END)  # under "Latest runs"
    run(page, "mine", "2.5")
    text = page.read_text()
    assert text.count("<!-- bench:mine -->") == 1 and text.count("<!-- /bench:mine -->") == 1
    assert "| a \\| b | 2.5 |" in text and "1.5" not in text
    # Everything outside the section is as it was.
    rest = re.sub(r"<!-- bench:mine -->.*?<!-- /bench:mine -->\n\n", "", text, flags=re.S)
    assert rest == PAGE
    section = text[text.index("<!-- bench:mine -->"):text.index("<!-- /bench:mine -->")]
    assert re.search(r"Run \d{4}-\d\d-\d\d \d\d:\d\d UTC on ", section)
    assert report.host() in section and "cores" in report.host()
    assert "| figure | ms |\n| --- | ---: |\n| a \\| b | 2.5 |\n\n- target: met" in section
    # What was printed is what was written.
    assert "| a \\| b | 2.5 |" in capsys.readouterr().out


def test_no_docs_prints_only(tmp_path):
    page = tmp_path / "benchmarks.md"
    page.write_text(PAGE)
    r = report.Report("mine", "Mine", page=page, docs=False)
    r.table("figure", "ms")
    r.row("a", 1)
    r.save()
    assert page.read_text() == PAGE


def test_a_section_key_that_would_break_the_markers_is_refused():
    with pytest.raises(ValueError, match="section key"):
        report.Report("two words", "x")


def test_the_real_page_has_the_marker_and_every_script_its_own_key():
    assert report.END in report.PAGE.read_text()
    keys = [k for script in sorted((ROOT / "bench").glob("*.py"))
            for k in re.findall(r'Report\(f?"([^"]+)"', script.read_text())]
    assert len(keys) >= 9 and len(keys) == len(set(keys)), keys
