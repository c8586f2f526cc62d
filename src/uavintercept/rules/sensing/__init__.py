"""rules.sensing."""
