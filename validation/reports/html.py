"""Small pieces shared by pedlab's HTML reports: figures as PNG bytes, embedded images, style."""

from __future__ import annotations

import base64
import html
import io

__all__ = ["STYLE", "figure_png", "image_tag", "page"]

STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
    "td,th{padding:2px 10px;text-align:left}table{border-collapse:collapse}"
    "tr:nth-child(even){background:#f3f3f3}"
)
"""The reports' CSS."""


def figure_png(figure: object, dpi: int = 110) -> bytes:
    """A matplotlib figure as PNG bytes."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")  # type: ignore[attr-defined]
    return buffer.getvalue()


def image_tag(data: bytes, alt: str = "") -> str:
    """An ``<img>`` with the PNG inlined (the page needs no other file)."""
    encoded = base64.b64encode(data).decode()
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{encoded}"/>'


def page(title: str, body: str) -> str:
    """A whole HTML page."""
    return (
        f'<!doctype html><html><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        f"<style>{STYLE}</style></head><body>{body}</body></html>"
    )
