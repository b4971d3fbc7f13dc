"""Test helper: read back the Markdown tables the comparison writes."""

from __future__ import annotations


def markdown_table(markdown: str, section: str) -> list[dict[str, str]]:
    """Rows of the table under `## section` as dicts keyed by the header."""
    lines = markdown.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"## {section}"))
    rows = []
    for line in lines[start + 1:]:
        if line.startswith("## "):
            break
        if line.startswith("|"):
            rows.append([c.strip() for c in line.strip("|").split("|")])
    header, body = rows[0], rows[2:]
    return [dict(zip(header, r, strict=True)) for r in body]
