"""Headless pictures of placements (PyBullet's TinyRenderer, no display needed)."""
