"""rules.defense."""
