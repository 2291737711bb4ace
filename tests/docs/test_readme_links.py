"""The README's links, which `mkdocs build --strict` does not see (the README is outside docs/).

Every relative link and image of README.md must name a file of the repository, and every
anchor a heading of the file it points into, as GitHub makes anchors from headings (where the
README is read).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
FENCE = re.compile(r"^(```|~~~)")


def prose(text: str) -> list[str]:
    """The lines outside fenced code blocks (a `# comment` in a bash block is no heading)."""
    lines, fenced = [], False
    for line in text.splitlines():
        if FENCE.match(line.lstrip()):
            fenced = not fenced
        elif not fenced:
            lines.append(line)
    return lines


def github_anchor(heading: str) -> str:
    """GitHub's anchor of a heading: its text without markup, lower-cased, punctuation
    dropped (letters, digits, '-', '_' and spaces kept), spaces made hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links: their text
    text = re.sub(r"<[^>]+>", "", text).replace("`", "").replace("*", "")
    text = re.sub(r"[^\w\- ]", "", text.strip().lower())
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for line in prose(path.read_text()):
        m = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        slug = github_anchor(m.group(1))
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")  # GitHub numbers repeated headings
    return out


def links(text: str) -> list[str]:
    body = "\n".join(prose(text))
    found = re.findall(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", body)
    found += re.findall(r"<img[^>]*\ssrc=\"([^\"]+)\"", body)
    return [t for t in found if not re.match(r"[a-z][a-z0-9+.-]*:", t)]  # http:, mailto:


def test_the_anchor_rule_is_githubs():
    assert github_anchor("Limits: what one client can take") == "limits-what-one-client-can-take"
    assert github_anchor("The first `/explain` benchmark (2026-12-12, before the design)") == (
        "the-first-explain-benchmark-2026-12-12-before-the-design")
    assert github_anchor("Reproducing the paper: object sorting (MuJoCo, DQN from pixels)") == (
        "reproducing-the-paper-object-sorting-mujoco-dqn-from-pixels")


def test_every_relative_link_of_the_readme_resolves():
    targets = links(README.read_text())
    assert any(t.startswith("docs/") for t in targets)  # the parser sees the links at all
    broken = []
    for target in targets:
        path, _, anchor = target.partition("#")
        file = (ROOT / path) if path else README
        if not file.is_file():
            broken.append(f"{target}: no file {path}")
        elif anchor and anchor not in anchors(file):
            broken.append(f"{target}: no heading of {path or 'README.md'} has #{anchor}")
    assert not broken, "\n".join(broken)


def test_a_broken_link_or_anchor_is_found(tmp_path):
    # The check itself: what it would report for a missing page and a missing anchor.
    page = tmp_path / "page.md"
    page.write_text("# Title\n\n```bash\n# not a heading\n```\n\n## Some `code`: here\n")
    assert anchors(page) == {"title", "some-code-here"}
    assert links("[a](docs/x.md#y) ![b](docs/p.png) [c](https://example.org) <img src=\"i.png\">"
                 "\n```\n[d](inside/a/fence.md)\n```\n") == ["docs/x.md#y", "docs/p.png", "i.png"]


def test_the_readme_reads_in_five_minutes():
    lines = README.read_text().splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines; move detail into docs/"
