"""rules.voronoi."""
