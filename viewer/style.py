"""Colours, sizes and draw order of the trace viewer (one place, so docs/viewer.md can cite it).

Sizes are in configuration-space units, where one lattice step is 1; workspace sizes
are in the scenario's length unit.  Draw order (2-D views only): higher is on top, so
the known forbidden set is always drawn over the faint true obstacles.
"""

from __future__ import annotations

Rgba = tuple[int, int, int, int]

BACKGROUND: Rgba = (18, 19, 23, 255)

# configuration space
FREE: Rgba = (38, 41, 50, 255)  # the box X, where the truth is free
TRUTH: Rgba = (88, 80, 118, 255)  # a truly forbidden lattice point (faint)
TRUTH_3D: Rgba = (110, 100, 150, 255)
BOUNDS: Rgba = (110, 114, 128, 255)
KNOWN: Rgba = (232, 62, 52, 255)  # the known forbidden set, union of Q(q^i)
FORGOTTEN: Rgba = (120, 50, 46, 255)  # learned earlier but not in the current set (per-call)
SENSED: Rgba = (255, 150, 40, 255)  # Q of the latest sensor call
BALL_PAST: Rgba = (70, 170, 190, 110)  # earlier sensor balls Y(q^n)
BALL_NOW: Rgba = (90, 230, 255, 255)  # the latest sensor ball
TRAJECTORY: Rgba = (245, 245, 245, 255)
ROBOT: Rgba = (255, 255, 255, 255)
START: Rgba = (200, 200, 200, 255)
PATH_CHANGE: Rgba = (255, 226, 40, 255)  # path-changing points q^n
PATH_CHANGE_SLICE: Rgba = (255, 226, 40, 170)  # ... projected on the slice
BLOCKED: Rgba = (255, 150, 40, 255)  # q^n -> the forbidden next point
CERTIFICATE: Rgba = (150, 120, 255, 90)  # the closed set behind "unreachable"
VIOLATION: Rgba = (255, 0, 0, 255)
CURRENT_TARGET: Rgba = (255, 255, 255, 230)  # a ring round q^T
GRASP: Rgba = (255, 200, 0, 255)  # a ring round the grasped target
AXIS: Rgba = (175, 178, 190, 255)  # the labelled axis arrows
TRAJECTORY_SLICE: Rgba = (245, 245, 245, 150)  # the trajectory projected on the slice

# each planned path L(q^n, q^T) gets the next colour of this cycle
PLAN_PALETTE: tuple[Rgba, ...] = (
    (74, 144, 255, 255),
    (0, 200, 170, 255),
    (190, 150, 255, 255),
    (255, 120, 190, 255),
    (150, 210, 255, 255),
    (200, 200, 90, 255),
)

# target states (class ids of cspace/targets)
ACTIVE, PRUNED, DROPPED, GRASPED = 0, 1, 2, 3
TARGET_CLASSES: tuple[tuple[int, str, Rgba], ...] = (
    (ACTIVE, "active (in B_T)", (70, 220, 100, 255)),
    (PRUNED, "pruned by Procedure1 (sensed forbidden)", (235, 70, 235, 255)),
    (DROPPED, "dropped by Procedure2 (proved unreachable)", (150, 150, 150, 255)),
    (GRASPED, "grasped", (255, 200, 0, 255)),
)
STATE_NAMES: tuple[str, ...] = ("active", "pruned", "dropped", "grasped")  # by class id

# workspace: the true obstacles in the purple of the configuration-space truth, so red
# means one thing only (the known forbidden set)
OBSTACLE: Rgba = (160, 140, 230, 255)
OBSTACLE_FILL: Rgba = (72, 64, 112, 255)
OBJECT: Rgba = (255, 200, 0, 255)
ARM: Rgba = (215, 225, 240, 255)
ARM_JOINT: Rgba = (120, 170, 255, 255)
ARM_TARGET: Rgba = (70, 220, 100, 110)
TIP_TRAIL: Rgba = (150, 170, 200, 160)

# workspace of a spatial (urdf) arm, 3-D, metres
ARM_3D: Rgba = (200, 212, 232, 255)  # the collision bodies at the current configuration
GHOST_3D: Rgba = (170, 150, 45, 255)  # the arm at each path-changing point (dim wireframe)
GHOSTS_SHOWN = 3  # the ghosts of the latest path-changing points drawn at a time
TARGET_ARM_3D: Rgba = (70, 220, 100, 90)  # the arm at the current q^T (wireframe)
OBSTACLE_3D: Rgba = (160, 140, 230, 200)  # obstacles: edges, over a faint see-through fill
TOLERANCE_3D: Rgba = (255, 200, 0, 120)  # the ball of radius tolerance round the object
TOOL: Rgba = (255, 255, 255, 255)  # the tool point now
R_TOOL = 0.012
R_TOOL_TRAIL = 0.004
R_OBJECT = 0.015
R_WIRE = 0.002  # line width of wireframes

# per-joint series (joints/qJ), one colour each
JOINT_PALETTE: tuple[Rgba, ...] = (
    (255, 99, 71, 255), (80, 200, 120, 255), (80, 160, 255, 255), (255, 210, 60, 255),
    (220, 110, 255, 255), (60, 220, 220, 255), (255, 150, 200, 255), (200, 200, 200, 255),
)

# the colour keys beside the 2-D views, each meaning written in its colour
TRUTH_KEY: Rgba = (150, 138, 200, 255)  # the truth's purple, light enough to read
CSPACE_LEGEND: tuple[tuple[str, Rgba], ...] = (
    ("true obstacle", TRUTH_KEY),
    ("known forbidden (every Q)", KNOWN),
    ("Q(q^n) of the latest call", SENSED),
    ("sensor ball Y(q^n)", BALL_NOW),
    ("planned path L(q^n, q^T)", PLAN_PALETTE[0]),
    ("trajectory", TRAJECTORY),
    ("path-changing point q^n", PATH_CHANGE),
    ("target in B_T", TARGET_CLASSES[0][2]),
    ("pruned by Procedure1", TARGET_CLASSES[1][2]),
    ("dropped by Procedure2", TARGET_CLASSES[2][2]),
    ("unreachable: closed set", (170, 145, 255, 255)),
    ("square: start q0", START),
    ("ring: q^T; gold ring: grasped", CURRENT_TARGET),
)
SLICE_LEGEND: tuple[tuple[str, Rgba], ...] = (
    ("exact, in the slice:", AXIS),
    ("true obstacle", TRUTH_KEY),
    ("known forbidden", KNOWN),
    ("projected on it:", AXIS),
    ("current plan", PLAN_PALETTE[0]),
    ("trajectory", TRAJECTORY),
    ("path-changing point q^n", PATH_CHANGE),
    ("target in B_T", TARGET_CLASSES[0][2]),
    ("square: q0; ring: q^T", CURRENT_TARGET),
)
LEGEND_X = 0.24  # the key's centre, right of the box, in box heights

# series
SERIES: tuple[tuple[str, str, Rgba], ...] = (  # entity under stats/, legend name, colour
    ("known_q", "|known Q|", KNOWN),
    ("moves", "moves", TRAJECTORY),
    ("n_bt", "N_BT", TARGET_CLASSES[0][2]),
    ("plans", "plans", PLAN_PALETTE[0]),
    ("path_changes", "path changes", PATH_CHANGE),
)

# sizes (configuration space: lattice steps)
R_TRUTH_3D = 0.08
SCALE_3D = 0.6  # point sizes in 3-D views, relative to 2-D
R_KNOWN = 0.5
R_KNOWN_3D = 0.1  # small, so the paths and path-changing points show through
R_KNOWN_SLICE = 0.36
R_START = 0.75  # half the side of the start's square
R_MARKER_LINE = 0.13
R_GRASP = 1.25  # grown with the lattice by viewer.draw.Frame.ring
R_AXIS = 0.06
R_PLAN_NOW = 0.1  # the current plan in a 3-D projection
R_TRAJECTORY_3D = 0.05
R_PLAN_SLICE = 0.1
R_TRAJECTORY_SLICE = 0.08
R_PATH_CHANGE_SLICE = 0.16
R_PATH_CHANGE_3D = 0.14
R_TARGET_SLICE = 0.35
R_SENSED = 0.22
R_PLAN = 0.12
R_TRAJECTORY = 0.2
R_ROBOT = 0.7
R_PATH_CHANGE = 0.45
R_TARGET = 0.55
R_TARGET_GRASPED = 0.9
R_CURRENT_TARGET = 0.9  # a ring, times the marker scale
R_CERTIFICATE = 0.3
R_VIOLATION = 0.35
R_VIOLATION_RING = 1.6
R_BALL_LINE = 0.06
R_BOUNDS = 0.1

# draw order (2-D)
D_TRUTH = 0.0
D_BOUNDS = 1.0
D_CERTIFICATE = 4.0
D_FORGOTTEN = 6.0
D_BALL_PAST = 8.0
D_KNOWN = 10.0
D_SENSED = 11.0
D_PLAN = 20.0
D_TRAJECTORY = 25.0
D_BLOCKED = 27.0
D_BALL_NOW = 28.0
D_PATH_CHANGE = 30.0
D_CURRENT_TARGET = 31.0
D_TARGET = 32.0
D_START = 34.0
D_GRASP = 36.0
D_ROBOT = 35.0
D_VIOLATION = 40.0
