"""hri-formal: formal methods for human-robot interaction."""

__version__ = "0.1.0"
