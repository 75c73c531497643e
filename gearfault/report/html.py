"""HTML building blocks of the report: escaping, tables, embedded figures, the page template.

The page is one self-contained file: figures are ``data:image/png;base64`` URIs, the style
sheet and the one script are inline, and a ``Content-Security-Policy`` meta tag forbids every
network request (``default-src 'none'``), so a browser refuses anything that is not embedded.
The inline script counts, once the page has loaded, how many ``<img>`` decoded
(``naturalWidth > 0``) and writes ``loaded/total`` into the element ``#figure-check``
(read by the test suite through headless Chromium).
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "CSP",
    "Figure",
    "format_value",
    "image_tag",
    "page",
    "png_data_uri",
    "table",
]

CSP = (
    "default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
    "script-src 'unsafe-inline'; base-uri 'none'; form-action 'none'"
)
"""Content-Security-Policy of the page: no network, only embedded images, style and script."""

_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
       color: #1b1f24; background: #fff; line-height: 1.45; }
header, main, footer { max-width: 1100px; margin: 0 auto; padding: 0 1.2em; }
header { border-bottom: 2px solid #24527a; padding-bottom: .6em; }
h1 { font-size: 1.6em; margin: .8em 0 .2em; }
h2 { font-size: 1.3em; margin-top: 2em; border-bottom: 1px solid #ccd; padding-bottom: .2em; }
h3 { font-size: 1.05em; margin-top: 1.4em; }
table { border-collapse: collapse; margin: .6em 0 1em; font-size: .86em; }
th, td { border: 1px solid #ccd; padding: .2em .5em; text-align: left; vertical-align: top; }
th { background: #eef2f7; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
figure { margin: 1em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #e3e6ea; }
figcaption { font-size: .85em; color: #444; }
.missing { color: #8a4b00; background: #fff6e5; border-left: 4px solid #e0a030;
           padding: .4em .8em; margin: .6em 0; }
.note { color: #333; font-size: .9em; }
.status-ok { color: #17652e; font-weight: 600; }
.status-missing { color: #8a4b00; font-weight: 600; }
.verdict-reproduced { color: #17652e; font-weight: 600; }
.verdict-partial { color: #8a6d00; font-weight: 600; }
.verdict-not-reproduced { color: #a01818; font-weight: 600; }
.verdict-healthy { color: #17652e; font-weight: 600; }
.verdict-faulty { color: #a01818; font-weight: 600; }
.verdict-chaotic { color: #8a6d00; font-weight: 600; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace;
            font-size: .88em; }
pre { background: #f5f7fa; padding: .6em; overflow-x: auto; }
nav ol { columns: 2; font-size: .92em; }
#figure-check { font-size: .8em; color: #555; }
"""

_SCRIPT = """
window.addEventListener("load", function () {
  var imgs = document.getElementsByTagName("img");
  var loaded = 0;
  for (var i = 0; i < imgs.length; i++) {
    if (imgs[i].complete && imgs[i].naturalWidth > 0) { loaded++; }
  }
  var el = document.getElementById("figure-check");
  el.setAttribute("data-loaded", String(loaded));
  el.setAttribute("data-total", String(imgs.length));
  el.textContent = "figures loaded: " + loaded + "/" + imgs.length;
});
"""


@dataclass(frozen=True)
class Figure:
    """A figure of the report: PNG bytes and a caption.

    Attributes
    ----------
    png : bytes
        The PNG file's bytes.
    caption : str
        Plain-text caption (escaped when written).
    alt : str
        Alternative text (defaults to the caption).
    """

    png: bytes
    caption: str
    alt: str = ""

    def __post_init__(self) -> None:
        if not self.png.startswith(b"\x89PNG\r\n\x1a\n"):
            raise ValueError(f"figure {self.caption!r}: the bytes are not a PNG file")

    def to_html(self) -> str:
        """``<figure>`` with the embedded image and its caption."""
        alt = self.alt or self.caption
        return (
            f"<figure>{image_tag(self.png, alt)}"
            f"<figcaption>{html.escape(self.caption)}</figcaption></figure>"
        )


def png_data_uri(png: bytes) -> str:
    """``data:image/png;base64,…`` of PNG bytes."""
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def image_tag(png: bytes, alt: str) -> str:
    """An ``<img>`` embedding ``png``."""
    return f'<img src="{png_data_uri(png)}" alt="{html.escape(alt, quote=True)}">'


def format_value(value: Any, digits: int = 4) -> str:
    """A number or text for a table cell: ``digits`` significant digits, ``nan`` kept."""
    if isinstance(value, bool) or value is None:
        return "" if value is None else str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "−inf"
        if value == 0.0:
            return "0"
        return f"{value:.{digits}g}"
    try:  # numpy scalars
        import numpy as np

        if isinstance(value, np.integer):
            return str(int(value))
        if isinstance(value, np.floating):
            return format_value(float(value), digits)
    except ImportError:  # pragma: no cover - numpy is a dependency
        pass
    return str(value)


def _is_number(value: Any) -> bool:
    if isinstance(value, bool):
        return False
    try:
        import numpy as np

        return isinstance(value, int | float | np.integer | np.floating)
    except ImportError:  # pragma: no cover
        return isinstance(value, int | float)


def table(
    rows: Iterable[Mapping[str, Any] | Sequence[Any]],
    columns: Sequence[str] | None = None,
    *,
    header: Sequence[str] | None = None,
    digits: int = 4,
    css_class: str = "",
) -> str:
    """An HTML table of ``rows`` (mappings keyed by ``columns`` or sequences in their order).

    Numbers are right-aligned with ``digits`` significant digits; text is escaped.
    """
    rows = list(rows)
    if columns is None:
        if rows and isinstance(rows[0], Mapping):
            columns = list(rows[0].keys())
        else:
            columns = []
    names = list(header) if header is not None else list(columns)
    out = [f'<table class="{html.escape(css_class)}">' if css_class else "<table>"]
    if names:
        out.append("<tr>" + "".join(f"<th>{html.escape(str(n))}</th>" for n in names) + "</tr>")
    for row in rows:
        cells = [row.get(c, "") for c in columns] if isinstance(row, Mapping) else list(row)
        tds = []
        for cell in cells:
            text = html.escape(format_value(cell, digits))
            tds.append(f'<td class="num">{text}</td>' if _is_number(cell) else f"<td>{text}</td>")
        out.append("<tr>" + "".join(tds) + "</tr>")
    out.append("</table>")
    return "".join(out)


def page(title: str, header_html: str, body_html: str, footer_html: str) -> str:
    """The whole document: head (CSP, inline style), header, body, footer, inline script."""
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{html.escape(title)}</title>\n"
        f"<style>{_STYLE}</style>\n</head>\n<body>\n"
        f"<header>{header_html}</header>\n<main>\n{body_html}\n</main>\n"
        f'<footer><p id="figure-check" data-loaded="" data-total="">figures not checked '
        f"(scripts disabled)</p>{footer_html}</footer>\n"
        f"<script>{_SCRIPT}</script>\n</body>\n</html>\n"
    )
