"""Terrain footprint maps for the hexapod demining walker: grid terrain, map_server files, seeded generators, complexity, and the terrain node."""
