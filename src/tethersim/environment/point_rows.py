"""The row layout of the array of points that `compiled.forces_at_points` and the forces'
twins over many points share: positions, velocities and tangents in (x, y, z) rows, the
forces per unit length the twins add to, and scratch rows a twin may use. Its own module
so that a force's file and compiled.py, which imports the forces, read one layout."""

POS, VEL, TAN, OUT, WORK = 0, 3, 6, 9, 12
WORK_ROWS = 5  # the scratch rows a twin may use
POINT_ROWS = WORK + WORK_ROWS
