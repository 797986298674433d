"""MotoObserver: a real-time multibody state observer for racing motorcycles."""

__version__ = "0.1.0"
