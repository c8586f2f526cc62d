"""uavintercept: UAV swarm active interception in 2D."""

__version__ = "0.1.0"
