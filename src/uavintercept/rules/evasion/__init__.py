"""rules.evasion."""
