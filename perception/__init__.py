"""Transparent-object perception on RGB-D frames (numpy + OpenCV; never imports MuJoCo)."""

__all__: list[str] = []
