"""Pictures of results: the tether's 3-D shape (snapshot, animation).

    geometry  - the drawn points, pure functions of a Dataset and a time index
    view      - the 3-D figure (matplotlib), shared by snapshots and animations
    snapshot  - snapshot(ds, at, path, frame, exaggerate)
    animate   - animate(ds, path, frame, exaggerate, fps, start, end, every)

Importing this package does not import matplotlib; the modules that draw do.
"""
