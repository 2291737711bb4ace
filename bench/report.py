"""The result tables of the bench scripts, printed as Markdown and written to docs/benchmarks.md.

Each script makes a `Report`, adds its tables and lines (each printed as it comes, so a long
run shows its progress), and calls `save()` at the end: that replaces the script's own section
of docs/benchmarks.md (between `<!-- bench:KEY -->` and `<!-- /bench:KEY -->`) with this run's
tables, dated and naming the host, and leaves every other section as it was. A script's first
run adds its section above the page's `END` marker. `--no-docs` (see `add_docs_flag`) prints
only, for trial runs.

What is printed is what is written: the console shows the same Markdown as the page.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shlex
import sys
import time
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"
END = "<!-- bench: the scripts add their first sections above this line -->"


def add_docs_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--docs", action=argparse.BooleanOptionalAction, default=True,
                        help="write this run's tables into its section of docs/benchmarks.md "
                             "(--no-docs: print only)")


def host() -> str:
    """The machine in words: system, CPU model and cores (figures differ by 4-5x between the
    hosts this project has run on, so every run says which it was)."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{platform.system()} {platform.release()} ({platform.machine()}), {cpu}, "
            f"{os.cpu_count()} cores, Python {platform.python_version()}")


def _load() -> str:
    try:
        return f"{os.getloadavg()[0]:.1f}"
    except OSError:  # not on every platform
        return "unknown"


class Report:
    """One run's section: `key` names it on the page (one per script, or per script and
    database where a script runs on each separately), `title` is its heading."""

    def __init__(self, key: str, title: str, *, docs: bool = True, page: Path = PAGE) -> None:
        if not re.fullmatch(r"[a-z0-9][a-z0-9_-]*", key):
            raise ValueError(f"section key {key!r}: lower-case letters, digits, '-' and '_'")
        self.key, self.title, self.docs, self.page = key, title, docs, page
        self.started = time.gmtime()
        self.load_at_start = _load()
        self.command = shlex.join(["python", *_script_args()])
        self.lines: list[str] = []

    def _emit(self, line: str) -> None:
        print(line, flush=True)
        self.lines.append(line)

    def table(self, *headers: str, right_from: int = 1) -> None:
        """Start a table; columns from `right_from` on are right-aligned (the numbers)."""
        if self.lines and self.lines[-1]:
            self._emit("")
        self._emit("| " + " | ".join(headers) + " |")
        self._emit("| " + " | ".join("---:" if i >= right_from else "---"
                                     for i in range(len(headers))) + " |")

    def row(self, *cells: object) -> None:
        self._emit("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")

    def note(self, text: str) -> None:
        """A line of its own below the tables (a ratio, a target met or not)."""
        if self.lines and self.lines[-1].startswith("|"):
            self._emit("")
        self._emit(f"- {text}")

    def section(self) -> str:
        stamp = time.strftime("%Y-%m-%d %H:%M UTC", self.started)
        head = [f"<!-- bench:{self.key} -->", f"### {self.title}", "",
                f"Run {stamp} on {host()}; load average {self.load_at_start} at the start, "
                f"{_load()} at the end. Command: `{self.command}`{_database()}.", ""]
        body = self.lines[1:] if self.lines[:1] == [""] else self.lines
        # A blank line ends the last table or list before the closing marker.
        return "\n".join([*head, *body, "", f"<!-- /bench:{self.key} -->"])

    def save(self) -> None:
        if not self.docs:
            return
        text = self.page.read_text()
        start, stop = f"<!-- bench:{self.key} -->", f"<!-- /bench:{self.key} -->"
        if start in text and stop in text:
            before, rest = text.split(start, 1)
            text = before + self.section() + rest.split(stop, 1)[1]
        elif END in text:
            before, after = text.split(END, 1)
            text = before + self.section() + "\n\n" + END + after
        else:
            text = text.rstrip("\n") + "\n\n" + self.section() + "\n"
        self.page.write_text(text)
        print(f"(written to {self.page}, section {self.key!r})", flush=True)


def _database() -> str:
    """Where the scripts that read XRL_TEST_DATABASE_URL (scripts/with-postgres.sh sets it)
    found a PostgreSQL server besides their own SQLite file."""
    url = os.environ.get("XRL_TEST_DATABASE_URL", "")
    return ", with PostgreSQL (`XRL_TEST_DATABASE_URL`)" if url.startswith("postgresql") else ""


def _script_args() -> list[str]:
    """The command line as run from the repository root, e.g. `bench/explain.py --repeats 50`."""
    script = Path(sys.argv[0]).resolve()
    try:
        shown = str(script.relative_to(PAGE.parents[1]))
    except ValueError:
        shown = sys.argv[0]
    return [shown, *sys.argv[1:]]
