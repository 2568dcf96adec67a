"""Shared building blocks: the grid's cell states, atomic I/O, rendering, configuration, parameter checks, geodesic search."""
