"""Visualisation: matplotlib frames for ``render_mode="rgb_array"``."""
