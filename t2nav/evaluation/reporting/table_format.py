"""A small table with a caption and notes, written as GitHub Markdown, LaTeX booktabs or JSON.

A table computed from result lines also carries their provenance
(:mod:`t2nav.evaluation.reporting.provenance_caption`): under the caption in Markdown, in the
caption in LaTeX, as ``provenance`` in JSON.

Introduced in notebook 06.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from t2nav.evaluation.reporting.provenance_caption import Provenance

_LATEX_SUBS = (
    ("\\", r"\textbackslash{}"),
    ("&", r"\&"),
    ("%", r"\%"),
    ("_", r"\_"),
    ("#", r"\#"),
    ("T²", r"T$^2$"),
    ("Δ", r"$\Delta$"),
    ("↑", r"$\uparrow$"),
    ("–", "--"),
    ("✓", r"\checkmark"),
    ("✗", r"$\times$"),
)


def latex_escape(text: str) -> str:
    """Escape LaTeX specials and map the few non-ASCII symbols the tables use.

    Introduced in notebook 06.
    """
    for a, b in _LATEX_SUBS:
        text = text.replace(a, b)
    return text


@dataclass
class Table:
    """A small table with a caption and notes.

    Attributes
    ----------
    columns : list of str
    rows : list of list of str, each as long as ``columns``
    caption : str
    notes : list of str, printed under the table
    midrules : row indices before which a rule is drawn
    align : one of "l", "c", "r" per column (default: first left, others right)
    wide : bool, LaTeX ``table*`` (spans both columns of a two-column paper)
    provenance : :class:`Provenance` of the lines the table comes from, or None

    Introduced in notebook 06.
    """

    columns: list[str]
    rows: list[list[str]]
    caption: str
    notes: list[str] = field(default_factory=list)
    midrules: list[int] = field(default_factory=list)
    align: str = ""
    wide: bool = False
    provenance: Provenance | None = None

    def __post_init__(self) -> None:
        if not self.align:
            self.align = "l" + "r" * (len(self.columns) - 1)
        if len(self.align) != len(self.columns) or set(self.align) - set("lcr"):
            raise ValueError(f"align must be one of l/c/r per column, got {self.align!r}")
        for i, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise ValueError(f"rows[{i}] has {len(row)} cells, expected {len(self.columns)}")

    def to_markdown(self) -> str:
        """GitHub-flavoured Markdown: caption in bold, the table, then the notes."""
        out = [f"**{self.caption}**", ""]
        if self.provenance is not None:
            out += [self.provenance.text(), ""]
        out.append("| " + " | ".join(self.columns) + " |")
        marks = {"l": ":---", "c": ":---:", "r": "---:"}
        out.append("|" + "|".join(marks[a] for a in self.align) + "|")
        for row in self.rows:
            out.append("| " + " | ".join(row) + " |")
        if self.notes:
            out.append("")
            out.extend(f"- {n}" for n in self.notes)
        return "\n".join(out) + "\n"

    def to_json(self) -> str:
        """The table's content as indented JSON (caption, columns, rows, notes), one file."""
        doc: dict = {"caption": self.caption}
        if self.provenance is not None:
            doc["provenance"] = self.provenance.to_dict()
        doc |= {
            "columns": self.columns,
            "rows": self.rows,
            "notes": self.notes,
        }
        return json.dumps(doc, ensure_ascii=False, indent=1) + "\n"

    def to_latex(self) -> str:
        """A booktabs ``table`` environment (needs ``\\usepackage{booktabs}``)."""
        env = "table*" if self.wide else "table"
        out = [rf"\begin{{{env}}}[t]", r"\centering", r"\small"]
        out.append(rf"\begin{{tabular}}{{{self.align}}}")
        out.append(r"\toprule")
        out.append(" & ".join(latex_escape(c) for c in self.columns) + r" \\")
        out.append(r"\midrule")
        for i, row in enumerate(self.rows):
            if i in self.midrules and i > 0:
                out.append(r"\midrule")
            out.append(" & ".join(latex_escape(c) for c in row) + r" \\")
        out.append(r"\bottomrule")
        out.append(r"\end{tabular}")
        said = [self.caption] + ([self.provenance.text()] if self.provenance else []) + self.notes
        caption = " ".join(latex_escape(t.rstrip(".") + ".") for t in said)
        out.append(rf"\caption{{{caption}}}")
        out.append(rf"\end{{{env}}}")
        return "\n".join(out) + "\n"
