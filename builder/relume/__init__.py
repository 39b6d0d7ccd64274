"""Relume: relightable images of coins from multi-light photographs (RTI)."""

__version__ = "0.1.0"
