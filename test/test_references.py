"""Citations in code resolve in docs/references.md: every key before a section, equation,
table, figure or algorithm is defined there, and no docstring cites a seed file number, an
outside note or an issue."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [p for d in ("shoe_floor_ros", "test", "tools") for p in (ROOT / d).rglob("*.py")]
CITE = re.compile(r"\b([A-Z]{3,7})(?:'s)? (?:Sec\.|Eq\.|Eqs\.|Table|Fig\.|Figs\.|Algorithm)")
BANNED = re.compile(r"\b[Ss]eeds? 00\d\b|models\.md|\b[Ii]ssue \d+")


def keys() -> set[str]:
    text = (ROOT / "docs" / "references.md").read_text()
    return set(re.findall(r"^\| `([A-Z]+)` \|", text, flags=re.M))


def test_references_define_the_paper_keys() -> None:
    assert {"SFI", "MOS", "WEAR", "MODELS"} <= keys()


def test_every_citation_key_resolves() -> None:
    known = keys()
    bad = [f"{p.relative_to(ROOT)}:{i}: {m.group(1)}" for p in SOURCES
           for i, line in enumerate(p.read_text().splitlines(), 1)
           for m in CITE.finditer(line) if m.group(1) not in known | {"REP", "ATI", "RDT", "COP"}]
    assert not bad, "citation keys not in docs/references.md:\n" + "\n".join(bad[:20])


def test_no_seed_numbers_outside_notes_or_issue_numbers_in_code() -> None:
    me = Path(__file__).resolve()
    bad = [f"{p.relative_to(ROOT)}:{i}: {line.strip()}" for p in SOURCES if p.resolve() != me
           for i, line in enumerate(p.read_text().splitlines(), 1) if BANNED.search(line)]
    assert not bad, "cite docs/references.md keys instead:\n" + "\n".join(bad[:20])
