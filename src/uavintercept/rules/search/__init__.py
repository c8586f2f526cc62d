"""rules.search."""
