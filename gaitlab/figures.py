"""Saving a figure: each one as PNG and PDF beside each other, written atomically."""

from __future__ import annotations

import io
import warnings
from pathlib import Path

from matplotlib.figure import Figure

from gaitlab.runs import write_atomic

FORMATS = ("png", "pdf")
DPI = 150


def save_figure(fig: Figure, stem: Path) -> list[Path]:
    """Writes `fig` as STEM.png and STEM.pdf; returns their paths."""
    paths = []
    for extension in FORMATS:
        buffer = io.BytesIO()
        with warnings.catch_warnings():
            # A figure too crowded for its layout is still drawn whole (as laid out without it): not the user's to fix.
            warnings.filterwarnings("ignore", message="constrained_layout not applied")
            fig.savefig(buffer, format=extension, dpi=DPI)
        path = stem.parent / f"{stem.name}.{extension}"  # not with_suffix: a run's name may hold dots
        write_atomic(path, buffer.getvalue())
        paths.append(path)
    return paths
