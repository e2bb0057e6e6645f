"""A small report builder: headings, paragraphs, tables and PNG figures, written as Markdown and as HTML."""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class Report:
    """Accumulates blocks, then writes ``<name>.md`` and ``<name>.html`` (figures as PNG files beside them)."""

    out_dir: Path
    title: str
    blocks: list[tuple[str, Any]] = field(default_factory=list)  # (kind, what the writers of that kind take)

    def __post_init__(self) -> None:
        self.out_dir = Path(self.out_dir)
        (self.out_dir / "figures").mkdir(parents=True, exist_ok=True)

    def heading(self, text: str, level: int = 2) -> None:
        self.blocks.append(("heading", (level, text)))

    def paragraph(self, text: str) -> None:
        self.blocks.append(("paragraph", text))

    def table(self, header: Sequence[str], rows: Sequence[Sequence[object]], caption: str = "") -> None:
        """A table; cells are formatted with ``str`` (format numbers before passing them)."""
        self.blocks.append(("table", (list(header), [[str(c) for c in r] for r in rows], caption)))

    def code(self, text: str) -> None:
        """A preformatted block (printed tables, parameters)."""
        self.blocks.append(("code", text))

    def figure(self, fig, name: str, caption: str, dpi: int = 110) -> Path:
        """Save a matplotlib figure as ``figures/<name>.png`` and reference it; closes the figure."""
        import matplotlib.pyplot as plt

        path = self.out_dir / "figures" / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        self.blocks.append(("figure", (f"figures/{name}.png", caption)))
        return path

    # --- writers ------------------------------------------------------------------------------------------------
    def markdown(self) -> str:
        out = [f"# {self.title}", ""]
        for kind, value in self.blocks:
            if kind == "heading":
                level, text = value
                out += ["#" * level + " " + text, ""]
            elif kind == "paragraph":
                out += [value, ""]
            elif kind == "code":
                out += ["```", value.rstrip(), "```", ""]
            elif kind == "table":
                header, rows, caption = value
                if caption:
                    out += [f"*{caption}*", ""]
                out.append("| " + " | ".join(header) + " |")
                out.append("|" + "---|" * len(header))
                out += ["| " + " | ".join(r) + " |" for r in rows]
                out.append("")
            elif kind == "figure":
                src, caption = value
                out += [f"![{caption}]({src})", "", f"*{caption}*", ""]
        return "\n".join(out)

    def html(self) -> str:
        e = html.escape
        out = [
            "<!DOCTYPE html>",
            "<html><head><meta charset='utf-8'>",
            f"<title>{e(self.title)}</title>",
            "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
            "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}"
            "th{background:#eee}img{max-width:100%}pre{background:#f6f6f6;padding:8px;overflow-x:auto}"
            "figcaption,caption{font-style:italic;color:#444}</style></head><body>",
            f"<h1>{e(self.title)}</h1>",
        ]
        for kind, value in self.blocks:
            if kind == "heading":
                level, text = value
                out.append(f"<h{level}>{e(text)}</h{level}>")
            elif kind == "paragraph":
                out.append(f"<p>{e(value)}</p>")
            elif kind == "code":
                out.append(f"<pre>{e(value)}</pre>")
            elif kind == "table":
                header, rows, caption = value
                out.append("<table>" + (f"<caption>{e(caption)}</caption>" if caption else ""))
                out.append("<tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr>")
                out += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in rows]
                out.append("</table>")
            elif kind == "figure":
                src, caption = value
                out.append(
                    f"<figure><img src='{e(src)}' alt='{e(caption)}'><figcaption>{e(caption)}</figcaption></figure>"
                )
        out.append("</body></html>")
        return "\n".join(out)

    def write(self, name: str = "report") -> Path:
        """Write ``<name>.md`` and ``<name>.html``; returns the Markdown path."""
        md = self.out_dir / f"{name}.md"
        md.write_text(self.markdown(), encoding="utf-8")
        (self.out_dir / f"{name}.html").write_text(self.html(), encoding="utf-8")
        return md
