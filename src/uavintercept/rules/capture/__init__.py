"""rules.capture."""
