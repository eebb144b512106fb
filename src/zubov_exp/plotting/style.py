"""One figure style for every plot: Agg backend, fixed size and dpi, labelled axes."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 150
STYLE = {
    "figure.figsize": (6.4, 4.8),
    "axes.grid": True,
    "grid.alpha": 0.3,
    "font.size": 11,
    "axes.titlesize": 12,
    "savefig.bbox": "tight",
}


#: a marker added to every figure's first title (``set_marker("small profile")``); None: none
_MARKER: list = [None]


def set_marker(text: str | None) -> None:
    """Mark the figures saved from now on (the app sets it from ``cfg.profile``)."""
    _MARKER[0] = text


def mark(fig) -> None:
    marker = _MARKER[0]
    if marker and fig.axes and f"[{marker}]" not in fig.axes[0].get_title():
        ax = fig.axes[0]
        ax.set_title(f"{ax.get_title()} [{marker}]".strip())


def new_figure(**kw):
    with plt.rc_context(STYLE):
        return plt.subplots(**kw)


def save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mark(fig)
    with plt.rc_context(STYLE):
        fig.savefig(path, dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    return path
