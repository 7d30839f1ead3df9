"""kinegen: property-aware transport motions from human velocity profiles."""

__version__ = "0.1.0"
