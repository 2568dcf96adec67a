"""Cell states of an occupancy grid and the label convention shared by every stage.

Occupancy grids are ``int8`` arrays of shape ``(G, G)`` (or ``(N, G, G)``) holding
one of the states below. Ground-truth label grids are ``int8`` arrays of the same
shape holding a class index in ``0 .. L-1`` on labelled free cells and
``NO_LABEL`` (-1) everywhere else (walls, outside, and free cells no room covers).
"""

FREE = 0
OCCUPIED = 1
UNKNOWN = 2
NO_LABEL = -1

STATE_NAMES = {FREE: "free", OCCUPIED: "occupied", UNKNOWN: "unknown"}
