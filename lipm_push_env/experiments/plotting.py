"""The commands' figures (``walk``, ``reproduce``, the evaluation report): made and saved here.

Figures are matplotlib :class:`~matplotlib.figure.Figure` objects, not pyplot's: they need no
backend or display, and nothing keeps them alive once saved, so there is nothing to close.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

LAYOUTS = ("constrained", "tight")


def figure(width_in: float, height_in: float, layout: str = "constrained") -> Figure:
    """A new figure of ``width_in`` x ``height_in`` inches laid out by one of :data:`LAYOUTS`.

    "constrained" is matplotlib's engine, run whenever the figure is drawn: it keeps the tick
    labels of side-by-side panels and outside legends apart. "tight" packs panels that share an
    axis with ``tight_layout`` when :func:`save` writes the figure.
    """
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {LAYOUTS}, got {layout!r}")
    return Figure(figsize=(width_in, height_in), layout="constrained" if layout == "constrained" else None)


def save(fig: Figure, path: Path, dpi: float) -> Path:
    """Write ``fig`` to ``path`` (PNG, ``dpi`` dots per inch); return the path.

    A figure without a layout engine (a "tight" one of :func:`figure`) is packed by
    ``tight_layout`` first, at the figure's own resolution, as pyplot's ``tight_layout()`` does.
    """
    if fig.get_layout_engine() is None:
        fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    return path
