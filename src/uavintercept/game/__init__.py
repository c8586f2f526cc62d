"""The game: initial draws and seeding, the step (``game.step``), the Python loop and the
compiled driver that play it, and ``simulate``."""
