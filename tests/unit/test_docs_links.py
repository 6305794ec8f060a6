"""The documentation holds together: README.md stays short, and every relative link in README.md
and docs/*.md names a file that exists and, with a ``#fragment``, a heading of that file.

Fragments follow GitHub's rule: the heading in lower case, every character that is not a letter,
digit, underscore, hyphen or space dropped, spaces turned into hyphens.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
README_MAX_LINES = 250
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def lines_of(path: Path) -> list[str]:
    """Every line; code blocks are indented, so none of their lines starts with '#'."""
    return path.read_text(encoding="utf-8").splitlines()


def anchor(heading: str) -> str:
    text = heading.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    return {anchor(line.lstrip("#")) for line in lines_of(path) if line.startswith("#")}


def relative_links(path: Path) -> list[str]:
    links = []
    for line in lines_of(path):
        for target in LINK.findall(line):
            if not re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                links.append(target)
    return links


def test_readme_is_at_most_250_lines():
    lines = (REPO / "README.md").read_text(encoding="utf-8").count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines (at most {README_MAX_LINES})"


def test_the_docs_exist():
    names = {p.name for p in DOCS}
    for name in ("simulation.md", "odometry.md", "slam.md", "navigation.md", "exploration.md",
                 "smach.md", "tests_and_benches.md", "speed.md"):
        assert name in names, f"docs/{name} is missing"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_relative_link_resolves(doc: Path):
    broken = []
    for target in relative_links(doc):
        file_part, _, fragment = target.partition("#")
        dest = (doc.parent / file_part).resolve() if file_part else doc
        if not dest.exists():
            broken.append(f"{target}: no file {dest.relative_to(REPO)}")
        elif fragment and dest.suffix == ".md" and fragment not in anchors(dest):
            broken.append(f"{target}: no heading #{fragment} in {dest.relative_to(REPO)}")
    assert not broken, f"{doc.relative_to(REPO)}: broken links:\n" + "\n".join(broken)


def test_anchor_follows_githubs_rule():
    assert anchor(" 2. /tf carried 32 roller frames") == "2-tf-carried-32-roller-frames"
    assert anchor("Cost against the world's size (`bench/world_scale.py`)") == \
        "cost-against-the-worlds-size-benchworld_scalepy"
    assert anchor("The report's findings, measured") == "the-reports-findings-measured"
