"""The documentation site's sources, checked statically (no Sphinx needed, a fraction of a second):
every link and image of README.md and docs/ reaches a file (and a heading, for `#anchor`), every
page named as `docs/NAME.md` exists, and every page is in the site's table of contents.
`make site` builds it with every Sphinx warning an error."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if "demos" not in p.relative_to(DOCS).parts)
DEMOS = sorted((ROOT / "demos").glob("*.py"))
SOURCES = [ROOT / "README.md", *PAGES]
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(([^)\s]+)\)")
EXTERNAL = ("http://", "https://", "mailto:")


def _prose(text: str) -> str:
    """The text outside fenced code blocks and inline code (where a bracket is no link)."""
    text = re.sub(r"^(```|~~~).*?^\1[^\n]*$", "", text, flags=re.M | re.S)
    return re.sub(r"`[^`\n]*`", "``", text)


def _slug(heading: str) -> str:
    """A heading's anchor as MyST (myst_heading_anchors) and GitHub make it."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    text = re.sub(r"^(```|~~~).*?^\1[^\n]*$", "", path.read_text(), flags=re.M | re.S)
    return {_slug(m[1]) for m in re.finditer(r"^#{1,6} (.+)$", text, re.M)}


def _links(path: Path) -> list[str]:
    return [m[1] for m in LINK.finditer(_prose(path.read_text())) if not m[1].startswith(EXTERNAL)]


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_link_and_image_reaches_its_file_and_heading(source):
    broken = []
    for target in _links(source):
        name, _, anchor = target.partition("#")
        path = (source.parent / name).resolve() if name else source
        if not path.exists():
            broken.append(f"{target}: no file {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")
        elif anchor and path.suffix == ".md" and anchor not in _anchors(path):
            broken.append(f"{target}: no heading #{anchor} in {path.relative_to(ROOT)}")
    assert not broken, f"{source.relative_to(ROOT)}: " + "; ".join(broken)


def test_the_figures_the_pages_show_are_there():
    shown = {(page.parent / t).resolve() for page in SOURCES for t in _links(page) if t.endswith((".png", ".svg"))}
    assert shown, "no page shows a figure"
    assert all(p.is_file() and p.stat().st_size > 1000 for p in shown), sorted(p for p in shown if not p.is_file())


def test_every_page_named_as_a_repository_path_exists():
    """`docs/model.md` and `demos/NAME.py` in the text are links on the site (docs/conf.py): each must name a page."""
    named = {m[1] for source in [*SOURCES, *DEMOS]
             for m in re.finditer(r"`(docs/[\w/.-]+\.md|demos/[\w-]+\.py)`", source.read_text())}
    assert named and not {n for n in named if not (ROOT / n).is_file()}


def test_every_page_and_demo_is_in_the_table_of_contents():
    listed = set()
    for page in PAGES:
        for block in re.findall(r"^```\{toctree\}\n(.*?)^```", page.read_text(), re.M | re.S):
            base = page.parent.relative_to(DOCS)
            listed |= {(base / line.strip()).as_posix() for line in block.splitlines()
                       if line.strip() and not line.startswith(":")}
    pages = {p.relative_to(DOCS).with_suffix("").as_posix() for p in PAGES} - {"index"}
    demos = {f"demos/{p.stem}" for p in DEMOS}
    assert (pages | demos) - listed == set(), "pages not in any toctree"
    assert listed - (pages | demos) == set(), "toctree entries without a page"


def test_the_demos_are_percent_scripts():
    """myst-nb reads them with jupytext as percent scripts (docs/conf.py)."""
    for demo in DEMOS:
        text = demo.read_text()
        assert "format_name: percent" in text and text.count("# %%") >= 3, demo.name
        assert re.search(r"^# %% \[markdown\]\n# # ", text, re.M), f"{demo.name}: no title cell"


def test_the_readme_is_a_front_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    for command in ("make install", "make test", "make run"):
        assert f"\n{command}" in text, command
    assert "## Limitations" in text and "docs/limitations.md" in text
