"""What every figure of the harness shares: pyplot on the Agg backend, and a fixed layout.

A fixed layout places the axes with margins given in inches (``fig.subplots_adjust``) instead of
``tight_layout`` or constrained layout, which measure every text of the figure before the real draw
measures them again (BENCHMARKS.md: about half of a figure's time).
"""

from __future__ import annotations

from typing import Any


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (no display; imported on first use)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def fixed_margins(fig: Any, *, left: float, right: float, bottom: float, top: float,
                  wspace: float | None = None, hspace: float | None = None) -> None:
    """Margins of the axes grid in inches; ``wspace``/``hspace`` as matplotlib's fractions of an axes."""
    width, height = fig.get_size_inches()
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                        top=1 - top / height, wspace=wspace, hspace=hspace)
