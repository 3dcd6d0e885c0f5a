"""sphref: a readable, fast 2D SPH reference solver after Szmidt & Hedzielski (2014)."""
__version__ = "0.1.0"
