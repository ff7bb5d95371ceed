"""The README is a front door (at most 200 lines) and every relative link in it and in docs/ resolves.

A link is `[text](target)` or `![alt](target)`; a target with a scheme (http:, mailto:) is not checked. The path
must exist relative to the file that links it, and an anchor `#slug` must be a heading of the target, slugged as
GitHub does (lower case; punctuation other than '-' and '_' dropped; each space becomes '-').
"""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").glob("*.md"))
PAGES = [ROOT / "README.md", *DOCS]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
README_MAX_LINES = 200


def prose_lines(path: Path):
    """(line number, text) of the lines outside fenced code blocks."""
    fenced = False
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            yield n, line


def slug(heading: str) -> str:
    text = heading.strip().lower().replace("`", "")
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set:
    return {slug(line.lstrip("#")) for _, line in prose_lines(path) if re.match(r"#{1,6} ", line)}


def links(path: Path):
    for n, line in prose_lines(path):
        for target in LINK.findall(re.sub(r"`[^`]*`", "", line)):  # code spans hold no links
            yield n, target


def broken_links(path: Path, root: Path = ROOT) -> list:
    bad = []
    for n, target in links(path):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):
            continue
        file_part, _, anchor = target.partition("#")
        dest = (path.parent / file_part).resolve() if file_part else path
        if not dest.exists():
            bad.append(f"{path.relative_to(root)}:{n}: {target} (no such file)")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            bad.append(f"{path.relative_to(root)}:{n}: {target} (no heading #{anchor} in {dest.name})")
    return bad


def test_slug_follows_github():
    assert slug("Two machines (robot + ground station)") == "two-machines-robot--ground-station"
    assert slug("Lever 1: the QP's input weighting") == "lever-1-the-qps-input-weighting"
    assert slug("osqp 0.6 and 1.x") == "osqp-06-and-1x"
    assert slug("C_E and the BCBF-QP") == "c_e-and-the-bcbf-qp"


def test_the_checker_finds_a_broken_link_and_a_broken_anchor(tmp_path):
    (tmp_path / "a.md").write_text("# Top\n\n[ok](b.md#there) [gone](c.md) [bad](b.md#nowhere)\n"
                                   "```\n[in code](ignored.md)\n```\n", encoding="utf-8")
    (tmp_path / "b.md").write_text("## There\n", encoding="utf-8")
    bad = broken_links(tmp_path / "a.md", root=tmp_path)
    assert len(bad) == 2 and "c.md (no such file)" in bad[0] and "#nowhere" in bad[1], bad


def test_readme_is_a_front_door():
    n = len((ROOT / "README.md").read_text(encoding="utf-8").splitlines())
    assert n <= README_MAX_LINES, f"README.md has {n} lines (at most {README_MAX_LINES}): move details to docs/"


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_relative_links_resolve(page):
    assert not broken_links(page), "\n".join(broken_links(page))


def test_every_docs_page_is_linked_from_the_readme():
    linked = {(ROOT / t.partition("#")[0]).resolve() for _, t in links(ROOT / "README.md")}
    orphans = [p.name for p in DOCS if p.resolve() not in linked]
    assert not orphans, f"docs pages not linked from README.md: {orphans}"
