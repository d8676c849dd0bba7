"""The docs as a reference: every name and every citation they give resolves.

* every ``airsusp.X`` (``airsusp.X.Y`` ...) cited in README.md, CONTRIBUTING.md
  and docs/*.md, in code or prose, imports or is an attribute;
* every ``docs/X.md section N`` (``sections 1-4``, ``sections 1, 2, 9``) in the
  docs, in src/ (docstrings, messages, presets, study files) and in tests/
  names a numbered section heading (``## N. Title``) of that page; a bare
  ``section N`` is one of the page it is written on if that page numbers its
  sections, else of the page last cited before it in the same paragraph (in
  the sources: the same docstring or message);
* every equation reference ``[N.k]`` in the docs and in src/'s strings (the
  report's texts) is an equation label of docs/model.md.

Nothing here compiles a kernel: modules are imported, not run.
"""

from __future__ import annotations

import ast
import importlib
import re
from functools import cache
from pathlib import Path

import pytest

import airsusp
from airsusp._lazy import type_checking_imports

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted(DOCS.glob("*.md"))]
PAGES = [page for page in PAGES if page.exists()]

#: ``airsusp.name.name...``; a trailing ``.`` ends a sentence, not a name.
NAME = re.compile(r"(?<![\w/.-])airsusp(?:\.[A-Za-z_]\w*)+")
#: ``docs/page.md section 4``, ``docs/page.md sections 1-4, 9``, ``(docs/page.md, section 6a)``.
NUMBER = r"\d+[a-z]?(?!\.?\d)"
NUMBERS = rf"{NUMBER}(?:\s*(?:-|–|,|and|to)\s*{NUMBER})*"
CITED = re.compile(rf"docs/(?P<page>[\w-]+\.md)[\s,`'\")]*(?:sections?|§)\s*(?P<numbers>{NUMBERS})")
#: A page named without a section (what a bare ``section N`` after it refers to).
PAGE = re.compile(r"docs/(?P<page>[\w-]+\.md)")
BARE = re.compile(rf"(?<![\w.])(?:[Ss]ections?|§)\s*(?P<numbers>{NUMBERS})")
HEADING = re.compile(r"^#{2,6}\s+(?P<number>\d+[a-z]?)\.\s", re.M)
#: Equation labels: ``    [4.2]  r > r_c: ...`` in docs/model.md's equation blocks.
LABEL = re.compile(r"^\s+\[(?P<label>\d+\.\d+)\]\s", re.M)
EQUATION = re.compile(r"\[(?P<label>[1-9]\d*\.[1-9]\d*)\]")
FENCE = re.compile(r"^```.*?^```", re.M | re.S)


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def _numbers(text: str) -> list[str]:
    """``"1-4, 9"`` -> ``["1", "4", "9"]`` (a range's two ends)."""
    return re.findall(NUMBER, text)


@cache
def _sections(page: str) -> frozenset[str]:
    path = DOCS / page
    return frozenset(HEADING.findall(path.read_text("utf-8"))) if path.exists() else frozenset()


def _paragraphs(text: str):
    """``(line, paragraph)`` of each blank-line separated paragraph."""
    line = 1
    for block in re.split(r"(\n\s*\n)", text):
        if block.strip():
            yield line, block
        line += block.count("\n")


def _source_strings(path: Path):
    """``(line, text)`` of every string constant of a Python file (docstrings, messages)."""
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            yield node.lineno, node.value


def _citations_in(text: str, own_page: str | None):
    """``(offset, page, number)`` of every section citation of a paragraph or string."""
    explicit = list(CITED.finditer(text))
    for match in explicit:
        for number in _numbers(match["numbers"]):
            yield match.start(), match["page"], number
    inside = [range(m.start(), m.end()) for m in explicit]
    for match in BARE.finditer(text):
        if any(match.start() in span for span in inside):
            continue
        before = [m["page"] for m in PAGE.finditer(text, 0, match.start())]
        page = own_page if own_page and _sections(own_page) else (before or [None])[-1]
        if page is None:
            continue  # another work's section (a book's, a standard's)
        for number in _numbers(match["numbers"]):
            yield match.start(), page, number


def _all_citations():
    found = []
    for path in PAGES:
        own = path.name if path.parent == DOCS else None
        for line, paragraph in _paragraphs(FENCE.sub(lambda m: "\n" * m[0].count("\n"),
                                                     path.read_text("utf-8"))):
            for offset, page, number in _citations_in(paragraph, own):
                found.append((f"{_rel(path)}:{line + paragraph.count(chr(10), 0, offset)}",
                              page, number))
    for folder in (ROOT / "src", ROOT / "tests"):
        for path in sorted(folder.rglob("*.py")):
            if path == Path(__file__).resolve():
                continue
            for line, text in _source_strings(path):
                for offset, page, number in _citations_in(text, None):
                    found.append((f"{_rel(path)}:{line + text.count(chr(10), 0, offset)}",
                                  page, number))
        for path in sorted(folder.rglob("*.toml")):
            text = path.read_text("utf-8")
            for match in CITED.finditer(text):
                for number in _numbers(match["numbers"]):
                    found.append((f"{_rel(path)}:{text.count(chr(10), 0, match.start()) + 1}",
                                  match["page"], number))
    return found


def _cited_names() -> list[str]:
    names = set()
    for path in PAGES:
        names.update(NAME.findall(path.read_text("utf-8")))
    return sorted(names)


def _resolve(dotted: str):
    """The object ``airsusp.a.b.c`` names: attributes, importing submodules on the way."""
    parts = dotted.split(".")
    value = importlib.import_module(parts[0])
    for depth, part in enumerate(parts[1:], start=2):
        try:
            value = getattr(value, part)
        except AttributeError:
            value = importlib.import_module(".".join(parts[:depth]))
    return value


@pytest.mark.parametrize("name", _cited_names())
def test_every_name_the_docs_cite_resolves(name):
    assert _resolve(name) is not None


def test_the_docs_cite_names_at_all():
    # The scan itself works: a few names every reader meets.
    assert {"airsusp.simulate", "airsusp.frequency_response", "airsusp.load_preset",
            "airsusp.ChatteringError"} <= set(_cited_names())


def test_every_section_citation_names_a_numbered_heading():
    citations = _all_citations()
    assert len(citations) > 100  # the scan finds them (about 200 in all)
    wrong = [f"{where}: docs/{page} section {number}" for where, page, number in citations
             if number not in _sections(page)]
    assert not wrong, "sections that do not exist:\n" + "\n".join(wrong)


def test_the_citation_scan_reads_every_form():
    text = ("docs/model.md section 4; docs/model.md\nsections 1-4, 9 and (docs/halfcar.md,"
            " section 6a); then section 2 and Seydel (2010), section 5.6")
    cited = [(page, number) for _, page, number in _citations_in(text, None)]
    assert cited == [("model.md", "4"), ("model.md", "1"), ("model.md", "4"),
                     ("model.md", "9"), ("halfcar.md", "6a"), ("halfcar.md", "2")]
    # On a page that numbers its sections a bare one is its own.
    text = "docs/atlas.md has the maps; the orbit of section 6."
    assert [(page, number) for _, page, number in _citations_in(text, "nonlinear-dynamics.md")
            ] == [("nonlinear-dynamics.md", "6")]
    assert [n for _, _, n in _citations_in("Kuznetsov 2004, section 10.3", None)] == []
    assert _sections("model.md") >= {str(n) for n in range(1, 13)}
    assert "6a" in _sections("halfcar.md")


def _equation_labels() -> set[str]:
    return set(LABEL.findall((DOCS / "model.md").read_text("utf-8")))


def test_every_equation_reference_is_a_label_of_the_model_page():
    labels = _equation_labels()
    assert {"1.2", "4.5", "9.5", "12.7"} <= labels
    wrong = []
    for path in PAGES:
        text = FENCE.sub("", path.read_text("utf-8"))
        wrong += [f"{_rel(path)}: [{m['label']}]" for m in EQUATION.finditer(text)
                  if m["label"] not in labels]
    for path in sorted((ROOT / "src").rglob("*.py")):
        for line, text in _source_strings(path):
            wrong += [f"{_rel(path)}:{line}: [{m['label']}]" for m in EQUATION.finditer(text)
                      if m["label"] not in labels]
    assert not wrong, "equations that docs/model.md does not label:\n" + "\n".join(wrong)


def test_all_lists_every_public_name_and_only_those():
    exports = type_checking_imports("airsusp", Path(airsusp.__file__).read_text("utf-8"))
    assert sorted(airsusp.__all__) == sorted(exports)
    assert len(set(airsusp.__all__)) == len(airsusp.__all__)


def test_every_exception_the_docs_name_is_public():
    from airsusp import errors

    classes = {name for name, value in vars(errors).items()
               if isinstance(value, type) and issubclass(value, errors.AirsuspError)}
    text = "\n".join(path.read_text("utf-8") for path in PAGES)
    named = {name for name in classes if re.search(rf"\b{name}\b", text)}
    assert {"ChatteringError", "ParameterError", "PhysicalRangeError"} <= named
    assert named <= set(airsusp.__all__)
    assert airsusp.ChatteringError is errors.ChatteringError
    from airsusp.vehicle_params import HalfCarParameters

    assert airsusp.HalfCarParameters is HalfCarParameters
