"""A4 pages composed with matplotlib: the lab report's PDF when no Chromium is at hand.

A document is a list of blocks (title, verdict box, headings, paragraphs, tables,
figures with their captions), laid out top to bottom on A4 pages (210 x 297 mm)
with 18 mm margins; a block that does not fit on the page starts the next one,
and a table that does not fit is split between its rows. Text is wrapped to the
text width and stays text in the PDF (TrueType fonts, so ``pdftotext`` reads it);
figures are drawn as vector graphics into their place on the page through
matplotlib sub-figures.
"""

from __future__ import annotations

import textwrap

__all__ = ["A4Document", "A4_IN", "MARGIN_IN"]

#: A4 page, inches (210 x 297 mm).
A4_IN = (8.27, 11.69)
#: Page margin, inches (18 mm).
MARGIN_IN = 0.71
#: Mean glyph width of DejaVu Sans over its font size, for wrapping (measured on English prose with matplotlib's
#: text extents: 0.52-0.55; the larger value keeps lines inside the text width).
_CHAR_EM = 0.56
_LINE = 1.32                                    # line height over the font size


def _wrap(text: str, width_in: float, size_pt: float) -> list[str]:
    n = max(8, int(width_in * 72 / (_CHAR_EM * size_pt)))
    out = []
    for para in str(text).split("\n"):
        out += textwrap.wrap(para, n, break_long_words=True, break_on_hyphens=False) or [""]
    return out


def _h(n_lines: int, size_pt: float) -> float:
    return n_lines * size_pt * _LINE / 72


class A4Document:
    """Blocks laid out on A4 pages and saved as one PDF.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = A4Document("A title")
    >>> d.paragraph("Some words " * 40)
    >>> d.table(["a", "b"], [["1", "2 um"]])
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.pdf"
    >>> d.save(p)
    1
    >>> p.read_bytes()[:5]
    b'%PDF-'
    """

    def __init__(self, title: str, subtitle: str = ""):
        self.width_in = A4_IN[0] - 2 * MARGIN_IN
        self.blocks: list[tuple[float, object]] = []
        self._keep: set[int] = set()
        self._text(title, 15, weight="bold")
        if subtitle:
            self._text(subtitle, 8, color="0.35")
        self._space(0.08)

    # -- blocks -------------------------------------------------------------------------------------------------
    def _space(self, h_in: float):
        self.blocks.append((h_in, None))

    def _text(self, text, size, *, weight="normal", color="0.1", indent_in=0.0, box=None):
        lines = _wrap(text, self.width_in - indent_in - (0.25 if box else 0.0), size)
        pad = 0.16 if box else 0.0

        def draw(page, x, y_top):
            page.text(x + indent_in / A4_IN[0] + (pad / 2) / A4_IN[0], y_top - (pad / 2) / A4_IN[1],
                      "\n".join(lines), va="top", ha="left", fontsize=size, weight=weight, color=color,
                      linespacing=_LINE, transform=page.transFigure,
                      bbox=None if box is None else {"boxstyle": "round,pad=0.5", "facecolor": box[0],
                                                     "edgecolor": box[1], "lw": 1.0})

        self.blocks.append((_h(len(lines), size) + pad + 0.05, draw))

    def heading(self, text: str):
        """A section heading."""
        self._space(0.12)
        self._text(text, 11.5, weight="bold")
        self._keep.add(len(self.blocks) - 1)                  # kept on the page of the block after it

    def paragraph(self, text: str, *, size: float = 8.5):
        """A wrapped paragraph."""
        self._text(text, size)
        self._space(0.04)

    def verdict(self, text: str, *, colour: str = "green"):
        """The verdict, in a coloured box (``"green"``, ``"red"`` or ``"grey"``)."""
        face, edge = {"green": ("#e6f4e8", "#3a9a4a"), "red": ("#fbeaea", "#c8453a")}.get(colour, ("#eeeeee", "#888"))
        self._space(0.05)
        self._text(text, 9.5, box=(face, edge))
        self._space(0.1)

    def table(self, header, rows, *, widths=None, size: float = 7.5):
        """A table (``header``: column names; ``rows``: lists of strings; ``widths``: column fractions)."""
        ncol = len(header)
        widths = widths or [1.0 / ncol] * ncol
        col_in = [w * self.width_in for w in widths]

        def cells(row):
            return [_wrap(c, max(w - 0.08, 0.3), size) for c, w in zip(row, col_in, strict=True)]

        def row_block(row, bold):
            wrapped = cells([str(c) for c in row])
            n = max(len(c) for c in wrapped)

            def draw(page, x, y_top):
                from matplotlib.lines import Line2D

                xx = x
                for c, w in zip(wrapped, col_in, strict=True):
                    page.text(xx + 0.03 / A4_IN[0], y_top - 0.025 / A4_IN[1], "\n".join(c), va="top", ha="left",
                              fontsize=size, weight="bold" if bold else "normal", linespacing=_LINE,
                              transform=page.transFigure, color="0.1")
                    xx += w / A4_IN[0]
                yb = y_top - (_h(n, size) + 0.06) / A4_IN[1]
                page.add_artist(Line2D([x, x + self.width_in / A4_IN[0]], [yb, yb], lw=0.4, color="0.75",
                                       transform=page.transFigure))

            return _h(n, size) + 0.07, draw

        self.blocks.append(row_block(header, True))
        for r in rows:
            self.blocks.append(row_block(r, False))
        self._space(0.08)

    def figure(self, draw, height_in: float, caption: str = ""):
        """A figure: ``draw(subfigure)`` fills a sub-figure of the text width and ``height_in`` tall."""
        cap = _wrap(caption, self.width_in, 7.5) if caption else []
        h_cap = _h(len(cap), 7.5) + 0.08 if cap else 0.0

        def place(page, x, y_top):
            # the sub-figure sits in the middle cell of a 3 x 3 grid over the whole page, so that the page's
            # constrained layout (no pads) gives it exactly this place and lays its axes out inside it
            above = 1 - y_top
            below = max(y_top - height_in / A4_IN[1], 1e-6)
            gs = page.add_gridspec(3, 3, height_ratios=[max(above, 1e-6), height_in / A4_IN[1], below],
                                   width_ratios=[x, self.width_in / A4_IN[0], max(1 - x - self.width_in / A4_IN[0],
                                                                                    1e-6)], hspace=0, wspace=0)
            draw(page.add_subfigure(gs[1, 1]))
            if cap:
                page.text(x, below - 0.04 / A4_IN[1], "\n".join(cap), va="top", ha="left", fontsize=7.5,
                          color="0.3", linespacing=_LINE, transform=page.transFigure, style="italic")

        self.blocks.append((height_in + h_cap + 0.1, place))

    # -- output -------------------------------------------------------------------------------------------------
    def save(self, path) -> int:
        """Lay the blocks out on pages and write the PDF to ``path``; returns the number of pages."""
        import matplotlib.pyplot as plt
        from matplotlib import rc_context
        from matplotlib.backends.backend_pdf import PdfPages

        usable = A4_IN[1] - 2 * MARGIN_IN
        pages: list[list] = [[]]
        used = 0.0
        for i, (h, draw) in enumerate(self.blocks):
            need = h + (self.blocks[i + 1][0] if i in self._keep and i + 1 < len(self.blocks) else 0.0)
            if used + min(need, usable) > usable and pages[-1]:
                if draw is None:                           # no space at the top of a page
                    continue
                pages.append([])
                used = 0.0
            pages[-1].append((h, draw))
            used += h
        with rc_context({"pdf.fonttype": 42, "font.family": "DejaVu Sans"}), PdfPages(path) as pdf:
            for k, blocks in enumerate(pages, 1):
                page = plt.figure(figsize=A4_IN, layout="constrained")
                page.get_layout_engine().set(w_pad=0, h_pad=0, wspace=0, hspace=0)
                y = 1 - MARGIN_IN / A4_IN[1]
                for h, draw in blocks:
                    if draw is not None:
                        draw(page, MARGIN_IN / A4_IN[0], y)
                    y -= h / A4_IN[1]
                page.text(0.5, MARGIN_IN / 2 / A4_IN[1], f"{k} / {len(pages)}", ha="center", fontsize=7,
                          color="0.5")
                pdf.savefig(page)
                plt.close(page)
        return len(pages)
