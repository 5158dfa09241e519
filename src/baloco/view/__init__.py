"""3D viewer: one self-contained, offline HTML page of a scenario, its plans and closed loops (and a robot)."""

from .page import THREE_VERSION, View, build_view, render_html, show, write_view
from .scene import COLORS, Overlay, scene

__all__ = ["COLORS", "THREE_VERSION", "Overlay", "View", "build_view", "render_html", "scene", "show", "write_view"]
