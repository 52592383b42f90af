"""Worlds, map formats, the collision model, the MAPF environment, datasets and path checks."""
