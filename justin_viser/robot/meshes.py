"""Rollin' Justin's meshes, made by the project from primitives with trimesh.

Every link gets a list of (material, mesh) parts in its own frame, and one convex hull for
collisions and distance queries.  The upper body (torso, head, arms, palms) is drawn in the
zero pose in ``base_link`` coordinates, where the robot stands upright with both arms stretched
30 degrees up and out, and moved into each link's frame with the zero-pose forward kinematics of
the table; fingers and the mobile base are drawn directly in their own frames.

Run ``python -m justin_viser.robot.meshes [--out DIR]`` to regenerate the STL files.
"""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import HalfspaceIntersection

from justin_viser.robot.base_design import BASE_HEIGHT_M, CORNERS, BaseDesign
from justin_viser.robot.table import BODIES, JOINTS, SIDES

MATERIALS: dict[str, tuple[float, float, float, float]] = {
    "aluminium": (0.70, 0.72, 0.75, 1.0),
    "anthracite": (0.20, 0.21, 0.23, 1.0),
    "blue": (0.0, 0.36, 0.66, 1.0),
    "rubber": (0.05, 0.05, 0.05, 1.0),
    "glass": (0.10, 0.16, 0.24, 1.0),
}

Part = tuple[str, trimesh.Trimesh]
Parts = dict[str, list[Part]]

MAX_HULL_VERTICES = 64
_DECIMALS = 6  # vertices are rounded to 1 um so that the files do not depend on float noise
_FINGERS = ("1thumb", "2tip", "3middle", "4ring")
_EX, _EY, _EZ = np.eye(3)


# --- primitives -------------------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    """``v`` scaled to length one."""
    return np.asarray(v, dtype=float) / np.linalg.norm(v)


def _frame(origin: np.ndarray, z: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Homogeneous transform with its z along ``z`` and its x as close to ``x`` as allowed."""
    z = _unit(z)
    x = _unit(np.asarray(x, dtype=float) - np.dot(x, z) * z)
    T = np.eye(4)
    T[:3, :3] = np.column_stack((x, np.cross(z, x), z))
    T[:3, 3] = origin
    return T


def _revolved(profile: list[tuple[float, float]], p0, axis, sections: int) -> trimesh.Trimesh:
    """Surface of revolution of an (r, h) profile about ``axis`` through ``p0`` (h along the axis)."""
    mesh = trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=sections)
    return mesh.apply_transform(_frame(p0, axis, _perpendicular(axis)))


def _perpendicular(axis: np.ndarray) -> np.ndarray:
    """Some unit vector perpendicular to ``axis`` (fixed choice, so meshes are reproducible)."""
    axis = _unit(axis)
    hint = _EX if abs(axis[0]) < 0.9 else _EY
    return _unit(np.cross(axis, hint))


def _cylinder(p0, p1, radius: float, sections: int = 40) -> trimesh.Trimesh:
    """Solid cylinder from point ``p0`` to point ``p1``."""
    return _frustum(p0, p1, radius, radius, sections)


def _frustum(p0, p1, r0: float, r1: float, sections: int = 40) -> trimesh.Trimesh:
    """Solid truncated cone, radius ``r0`` at ``p0`` and ``r1`` at ``p1``."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    h = float(np.linalg.norm(p1 - p0))
    return _revolved([(0.0, 0.0), (r0, 0.0), (r1, h), (0.0, h)], p0, p1 - p0, sections)


def _sphere(center, radius: float, count: int = 16) -> trimesh.Trimesh:
    """UV sphere."""
    return trimesh.creation.uv_sphere(radius, count=[count, count]).apply_translation(center)


def _hull(*meshes: trimesh.Trimesh) -> trimesh.Trimesh:
    """Convex hull of the union of ``meshes`` (a cheap way to blend primitives into one shell)."""
    return trimesh.convex.convex_hull(np.vstack([m.vertices for m in meshes]))


def _rounded_box(lo, hi, radius: float, transform: np.ndarray | None = None) -> trimesh.Trimesh:
    """Box from corner ``lo`` to corner ``hi`` with edges rounded by ``radius``."""
    lo, hi = np.asarray(lo, dtype=float) + radius, np.asarray(hi, dtype=float) - radius
    ball = trimesh.creation.uv_sphere(radius, count=[6, 6]).vertices
    corners = np.array(list(itertools.product(*zip(lo, hi))))
    mesh = trimesh.convex.convex_hull((corners[:, None, :] + ball[None]).reshape(-1, 3))
    return mesh if transform is None else mesh.apply_transform(transform)


def _stadium(c0, c1, axis, r0: float, r1: float, w0: float, w1: float, sections: int = 40) -> trimesh.Trimesh:
    """Plate with round ends: hull of two discs about ``axis`` at ``c0`` / ``c1``, spanning w0..w1 along it."""
    axis = _unit(axis)
    discs = [_cylinder(c + w0 * axis, c + w1 * axis, r, sections) for c, r in ((c0, r0), (c1, r1))]
    return _hull(*discs)


def _moved(parts: list[Part], T: np.ndarray) -> list[Part]:
    """Parts carried by the rigid transform ``T``."""
    return [(mat, mesh.copy().apply_transform(T)) for mat, mesh in parts]


# --- kinematics -------------------------------------------------------------------------------


def _rpy_matrix(xyz, rpy) -> np.ndarray:
    """Child frame in the parent frame: translation ``xyz``, rotation Rz(yaw) Ry(pitch) Rx(roll)."""
    T = trimesh.transformations.euler_matrix(rpy[0], rpy[1], rpy[2], "sxyz")
    T[:3, 3] = xyz
    return T


def _zero_pose() -> dict[str, np.ndarray]:
    """Every table link's frame in base_link with all joints at zero."""
    frames = {"base_link": np.eye(4)}
    for row in JOINTS:
        frames[row.child] = frames[row.parent] @ _rpy_matrix(row.xyz, row.rpy)
    return frames


def _joint(child: str) -> np.ndarray:
    """Transform of ``child``'s frame in its parent's frame at zero joint angle."""
    row = next(r for r in JOINTS if r.child == child)
    return _rpy_matrix(row.xyz, row.rpy)


# --- torso and head (zero pose, base_link coordinates) ---------------------------------------

_TURNTABLE_DROP_M = 0.086  # torso1's turntable sits this far below the hip axis, on base_link's bearing ring


def _torso_parts(T0: dict[str, np.ndarray]) -> Parts:
    """Turntable, lower torso fork, upper torso beam and chest, drawn upright in base_link."""
    hip, waist, chest = (T0[n][:3, 3] for n in ("torso2", "torso3", "torso4"))
    head = T0["head1"][:3, 3]
    torso1 = [
        ("anthracite", _cylinder(hip - _TURNTABLE_DROP_M * _EZ, hip - 0.068 * _EZ, 0.11, 48)),
        ("aluminium", _rounded_box(hip + (-0.055, -0.07, -0.075), hip + (0.055, 0.07, -0.01), 0.015)),
        ("aluminium", _cylinder(hip - 0.078 * _EY, hip + 0.078 * _EY, 0.062, 48)),
    ]
    back_plate = _rounded_box(waist + (-0.068, -0.086, -0.21), waist + (-0.054, 0.086, -0.09), 0.005)
    torso2: list[Part] = [("anthracite", back_plate)]
    for s in (1.0, -1.0):
        torso2.append(("aluminium", _stadium(hip, waist, s * _EY, 0.068, 0.062, 0.082, 0.100, 48)))
        for c in (hip, waist):
            torso2.append(("anthracite", _cylinder(c + s * 0.100 * _EY, c + s * 0.106 * _EY, 0.048)))
    torso3 = [
        ("aluminium", _stadium(waist, chest, _EY, 0.06, 0.058, -0.07, 0.07, 48)),
        ("blue", _rounded_box(waist + (0.050, -0.045, 0.075), chest + (0.063, 0.045, -0.075), 0.004)),
    ]
    torso4: list[Part] = []
    for s in (1.0, -1.0):
        torso4.append(("aluminium", _stadium(chest, chest + 0.10 * _EZ, s * _EY, 0.06, 0.06, 0.075, 0.095, 48)))
        torso4.append(("anthracite", _cylinder(chest + s * 0.095 * _EY, chest + s * 0.101 * _EY, 0.045)))
    lower = _rounded_box(chest + (-0.06, -0.09, 0.065), chest + (0.12, 0.09, 0.09), 0.02)
    upper = _rounded_box(chest + (-0.08, -0.16, 0.115), chest + (0.17, 0.16, 0.165), 0.025)
    plate_lower = _rounded_box(chest + (0.116, -0.055, 0.072), chest + (0.127, 0.055, 0.088), 0.004)
    plate_upper = _rounded_box(chest + (0.166, -0.11, 0.122), chest + (0.177, 0.11, 0.152), 0.004)
    torso4 += [
        ("aluminium", _hull(lower, upper)),
        ("blue", _hull(plate_lower, plate_upper)),
        ("anthracite", _cylinder((head[0], 0.0, chest[2] + 0.14), head - 0.062 * _EZ, 0.04)),
    ]
    for side in SIDES:
        shoulder, axis = _arm_line(T0, side)[:2]
        flange = shoulder - 0.13 * axis
        torso4.append(("aluminium", _cylinder(shoulder - 0.23 * axis, flange - 0.008 * axis, 0.064, 48)))
        torso4.append(("anthracite", _cylinder(flange - 0.008 * axis, flange, 0.067, 48)))
    return {"torso1": torso1, "torso2": torso2, "torso3": torso3, "torso4": torso4}


def _head_parts(T0: dict[str, np.ndarray]) -> Parts:
    """Pan unit with its tilt fork (head1) and the head with the stereo camera pair (head2)."""
    h = T0["head1"][:3, 3]
    head1: list[Part] = [
        ("anthracite", _cylinder(h - 0.062 * _EZ, h - 0.050 * _EZ, 0.05)),
        ("anthracite", _rounded_box(h + (-0.025, -0.098, -0.062), h + (0.025, 0.098, -0.048), 0.005)),
    ]
    for s in (1.0, -1.0):
        foot = _rounded_box(h + (-0.025, -0.005, -0.062), h + (0.025, 0.005, -0.05), 0.004)
        foot.apply_translation(s * 0.093 * _EY)
        head1.append(("anthracite", _hull(foot, _cylinder(h + s * 0.088 * _EY, h + s * 0.098 * _EY, 0.025))))
    shell = _rounded_box(h + (-0.065, -0.085, -0.04), h + (0.085, 0.085, 0.10), 0.035)
    head2: list[Part] = [
        ("aluminium", shell),
        ("anthracite", _rounded_box(h + (0.060, -0.075, -0.022), h + (0.092, 0.075, 0.078), 0.018)),
        ("aluminium", _cylinder(h - 0.104 * _EY, h + 0.104 * _EY, 0.018)),
    ]
    for s in (1.0, -1.0):
        eye = h + (0.0, s * 0.04, 0.03)
        head2 += [
            ("anthracite", _cylinder(eye + 0.085 * _EX, eye + 0.118 * _EX, 0.022)),
            ("aluminium", _cylinder(eye + 0.112 * _EX, eye + 0.120 * _EX, 0.024)),
            ("glass", _cylinder(eye + 0.118 * _EX, eye + 0.122 * _EX, 0.016)),
        ]
    return {"head1": head1, "head2": head2}


# --- arms (zero pose, base_link coordinates) --------------------------------------------------


def _arm_line(T0: dict[str, np.ndarray], side: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Shoulder, unit direction of the stretched arm, elbow and wrist centre at the zero pose."""
    shoulder, elbow, wrist = (T0[f"{side}_arm{i}"][:3, 3] for i in (1, 3, 5))
    return shoulder, _unit(elbow - shoulder), elbow, wrist


def _knuckle(center: np.ndarray, axis: np.ndarray, radius: float, length: float) -> list[Part]:
    """Pitch-joint drum of the lightweight arm: silver body between dark end rings."""
    axis = _unit(axis)
    half = 0.5 * length
    parts: list[Part] = [("aluminium", _cylinder(center - half * axis, center + half * axis, radius, 48))]
    for s in (1.0, -1.0):
        end = center + s * half * axis
        parts.append(("anthracite", _cylinder(end - s * 0.012 * axis, end + s * 0.002 * axis, radius + 0.002, 48)))
        parts.append(("aluminium", _cylinder(end, end + s * 0.006 * axis, 0.6 * radius, 32)))
    return parts


def _ring(center: np.ndarray, axis: np.ndarray, radius: float, width: float = 0.02) -> Part:
    """Dark band of a roll joint between two tubes."""
    return ("anthracite", _cylinder(center - 0.5 * width * axis, center + 0.5 * width * axis, radius, 48))


def _arm_parts(T0: dict[str, np.ndarray], side: str) -> Parts:
    """One DLR lightweight arm: silver tubes, pitch drums at shoulder and elbow, a ball wrist."""
    s, u, e, w = _arm_line(T0, side)
    a2, a4, a7 = (T0[f"{side}_arm{i}"][:3, 2] for i in (2, 4, 7))
    mid_upper, mid_fore = s + 0.2 * u, e + 0.2 * u
    return {
        f"{side}_arm1": [
            _ring(s - 0.122 * u, u, 0.065, 0.016),
            ("aluminium", _cylinder(s - 0.114 * u, s, 0.062, 48)),
            *_knuckle(s, a2, 0.066, 0.138),
        ],
        f"{side}_arm2": [("aluminium", _cylinder(s + 0.04 * u, mid_upper - 0.01 * u, 0.060, 48))],
        f"{side}_arm3": [
            _ring(mid_upper, u, 0.062),
            ("aluminium", _cylinder(mid_upper + 0.01 * u, e, 0.058, 48)),
            *_knuckle(e, a4, 0.062, 0.128),
        ],
        f"{side}_arm4": [("aluminium", _cylinder(e + 0.04 * u, mid_fore - 0.01 * u, 0.055, 48))],
        f"{side}_arm5": [
            _ring(mid_fore, u, 0.057),
            ("aluminium", _frustum(mid_fore + 0.01 * u, w - 0.058 * u, 0.053, 0.046, 48)),
            _ring(w - 0.052 * u, u, 0.048, 0.012),
        ],
        f"{side}_arm6": [
            ("anthracite", _sphere(w, 0.046)),
            ("aluminium", _cylinder(w - 0.049 * a7, w + 0.049 * a7, 0.018)),
        ],
        f"{side}_arm7": [
            ("aluminium", _frustum(w + 0.034 * u, w + 0.085 * u, 0.030, 0.040, 40)),
            ("aluminium", _cylinder(w + 0.085 * u, w + 0.1011 * u, 0.046, 48)),
        ],
    }


# --- hands ------------------------------------------------------------------------------------


def _palm_parts(side: str) -> list[Part]:
    """DLR Hand II palm in the arm7 frame: a thick plate behind the finger knuckles and a thumb root."""
    thumb = _joint(f"{side}_1thumb_base")[:3, 3]
    m = np.sign(thumb[2])  # the thumb sits on +z of arm7 for the right hand, -z for the left
    z_lo, z_hi = sorted((m * 0.052, -m * 0.078))
    plate = _rounded_box((-0.012, 0.1011, z_lo), (0.062, 0.212, z_hi), 0.014)  # ends short of the flexion drums
    root = _hull(
        _rounded_box((-0.01, 0.115, min(0.0, m * 0.05)), (0.03, 0.175, max(0.0, m * 0.05)), 0.012),
        _sphere(thumb + (0.019, -0.029, 0.0), 0.016),
    )
    # the fingers curl towards -x, so +x is the back of the hand
    back = _rounded_box((0.058, 0.118, z_lo + 0.012), (0.066, 0.198, z_hi - 0.012), 0.003)
    return [("anthracite", plate), ("anthracite", root), ("aluminium", back)]


def _finger_joint(radius: float, half_width: float) -> list[Part]:
    """Flexion joint of a finger at the link origin: dark drum about z with a silver pin through it."""
    return [
        ("anthracite", _cylinder((0, 0, -half_width), (0, 0, half_width), radius, 32)),
        ("aluminium", _cylinder((0, 0, -half_width - 0.002), (0, 0, half_width + 0.002), 0.45 * radius, 16)),
    ]


def _finger_parts() -> dict[str, list[Part]]:
    """One finger's links in their own frames (x along the finger, flexion about z), keyed by suffix."""
    base = [
        ("anthracite", _rounded_box((-0.040, -0.0135, -0.0135), (-0.013, 0.0135, 0.0135), 0.005)),
        ("aluminium", _cylinder((0, 0, -0.013), (0, 0, 0.013), 0.006, 16)),
    ]
    proximal = [
        *_finger_joint(0.0115, 0.0125),
        ("anthracite", _rounded_box((0.004, -0.0115, -0.012), (0.064, 0.0115, 0.012), 0.006)),
        ("aluminium", _rounded_box((0.016, -0.0125, -0.008), (0.052, -0.0105, 0.008), 0.001)),  # finger's back
    ]
    middle = [
        *_finger_joint(0.0105, 0.0115),
        ("anthracite", _rounded_box((0.004, -0.0105, -0.011), (0.030, 0.0105, 0.011), 0.005)),
    ]
    # the distal link's frame is turned by -90 deg: the fingertip runs along its +y, the pad faces -x
    distal = [
        *_finger_joint(0.0095, 0.0105),
        (
            "anthracite",
            _hull(
                _rounded_box((-0.0095, 0.004, -0.0100), (0.0095, 0.020, 0.0100), 0.004),
                _sphere(0.028 * _EY, 0.0085, 16),
            ),
        ),
        ("rubber", _rounded_box((-0.0115, 0.008, -0.0085), (-0.005, 0.032, 0.0085), 0.003)),
    ]
    return {"_base": base, "2": proximal, "3": middle, "4": distal}


# --- mobile base (base_link and the corner frames) --------------------------------------------


def _octagon(design: BaseDesign, inset: float, cut_m: float) -> np.ndarray:
    """Chassis footprint with its corners cut square to the legs' diagonals, shrunk by ``inset``."""
    hx, hy, d = design.chassis_length_m / 2 - inset, design.chassis_width_m / 2 - inset, cut_m - inset
    nx, ny = design.leg_direction("front_left")
    # where the front-left cut meets the front wall and the left wall; the other corners mirror it
    quadrant = np.array([(hx, (d - hx * nx) / ny), ((d - hy * ny) / nx, hy)])
    return np.vstack([quadrant * (sx, sy) for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


_SKIRT_CUT_M = 0.28  # distance of the skirt's corner cuts from the centre, clear of the wheels at home extension
_SKIRT_TOP_M = 0.10  # the wheels tuck under the full-size chassis above this height


def _chassis_parts(design: BaseDesign) -> list[Part]:
    """base_link: a tall dark chassis on an octagonal skirt, silver panels with a blue band, top bearing."""
    r = 0.02
    corners = _octagon(design, r, _SKIRT_CUT_M)
    skirt = _hull(*[_cylinder((x, y, design.chassis_bottom_m), (x, y, _SKIRT_TOP_M), r, 16) for x, y in corners])
    hx, hy, top = design.chassis_length_m / 2, design.chassis_width_m / 2, design.chassis_top_m
    turntable = _joint("torso1")[2, 3] - _TURNTABLE_DROP_M
    parts: list[Part] = [
        ("anthracite", skirt),
        ("anthracite", _rounded_box((-hx, -hy, _SKIRT_TOP_M), (hx, hy, top - 0.015), 0.03)),
        ("aluminium", _rounded_box((-hx + 0.01, -hy + 0.01, top - 0.025), (hx - 0.01, hy - 0.01, top), 0.012)),
        ("anthracite", _cylinder((0, 0, top), (0, 0, turntable - 0.001), 0.125, 48)),
    ]
    parts += _side_panels(hx, hy, 0.17, top - 0.17, "aluminium", 0.004)
    parts += _side_panels(hx, hy, top - 0.135, top - 0.105, "blue", 0.008)
    for corner in CORNERS:
        n = np.append(design.leg_direction(corner), 0.0)
        collar = _frame(np.append(_SKIRT_CUT_M * n[:2], design.leg_height_m), n, _EZ)
        parts.append(("aluminium", _rounded_box((-0.04, -0.055, -0.01), (0.045, 0.055, 0.0015), 0.004, collar)))
    return parts


def _side_panels(hx: float, hy: float, z0: float, z1: float, material: str, proud: float) -> list[Part]:
    """Four flat panels on the chassis walls between heights z0 and z1, ``proud`` out of the wall."""
    inset, t = 0.055, 0.006
    return [
        (material, _rounded_box((-hx + inset, hy - t, z0), (hx - inset, hy + proud, z1), 0.003)),
        (material, _rounded_box((-hx + inset, -hy - proud, z0), (hx - inset, -hy + t, z1), 0.003)),
        (material, _rounded_box((hx - t, -hy + inset, z0), (hx + proud, hy - inset, z1), 0.003)),
        (material, _rounded_box((-hx - proud, -hy + inset, z0), (-hx + t, hy - inset, z1), 0.003)),
    ]


def _leg_parts() -> list[Part]:
    """{corner}_leg: slide beam running back into the chassis and the steering bearing housing."""
    # the beam rides above the slide axis so that it clears the fork crown and the tyre under it
    return [
        ("aluminium", _rounded_box((-0.25, -0.03, -0.004), (-0.02, 0.03, 0.044), 0.006)),
        ("anthracite", _cylinder((0, 0, -0.005), (0, 0, 0.058), 0.045, 48)),
        ("blue", _cylinder((0, 0, 0.058), (0, 0, 0.064), 0.036, 48)),
    ]


def _steer_parts(design: BaseDesign) -> list[Part]:
    """{corner}_steer: fork crown under the housing and two fork legs down to the wheel axle."""
    axle = design.leg_height_m + BASE_HEIGHT_M - design.wheel_radius_m
    y_in = design.wheel_width_m / 2 + 0.005
    parts: list[Part] = [("aluminium", _cylinder((0, 0, -0.018), (0, 0, -0.006), 0.042, 48))]
    for s in (1.0, -1.0):
        y0, y1 = sorted((s * y_in, s * (y_in + 0.011)))
        top = _rounded_box((-0.022, y0, -0.018), (0.022, y1, -0.010), 0.003)
        fork_leg = _hull(top, _cylinder((0, y0, -axle), (0, y1, -axle), 0.02, 32))
        parts.append(("anthracite", fork_leg))
        cap = _cylinder((0, s * (y_in + 0.011), -axle), (0, s * (y_in + 0.016), -axle), 0.011, 24)
        parts.append(("aluminium", cap))
    return parts


def _wheel_parts(design: BaseDesign) -> list[Part]:
    """{corner}_wheel: black tyre, silver rim with five spokes over a blue disc, dark hub (axis y)."""
    R, half = design.wheel_radius_m, design.wheel_width_m / 2
    c, inner = 0.008, R - 0.024
    corner = np.linspace(0.0, np.pi / 2, 5)
    tyre = [(inner, -half + 0.002)]  # counter-clockwise in (r, h), so the normals face outward
    tyre += [(R - c + c * np.sin(a), -half + c - c * np.cos(a)) for a in corner]
    tyre += [(R - c + c * np.cos(a), half - c + c * np.sin(a)) for a in corner]
    tyre += [(inner, half - 0.002), (inner, -half + 0.002)]
    rim = [(R - 0.034, -0.019), (R - 0.022, -0.019), (R - 0.022, 0.019), (R - 0.034, 0.019), (R - 0.034, -0.019)]
    parts: list[Part] = [
        ("rubber", _revolved(tyre, np.zeros(3), _EY, 56)),
        ("aluminium", _revolved(rim, np.zeros(3), _EY, 56)),
        ("blue", _cylinder((0, -0.004, 0), (0, 0.004, 0), R - 0.03, 48)),
        ("anthracite", _cylinder((0, -0.022, 0), (0, 0.022, 0), 0.017, 32)),
    ]
    for k in range(5):
        a = 2 * np.pi * k / 5
        radial = np.array([np.cos(a), 0.0, np.sin(a)])
        T = _frame(np.zeros(3), radial, _EY)
        for s in (1.0, -1.0):
            spoke = _rounded_box((-0.006, -0.0045, 0.012), (0.006, 0.0045, R - 0.03), 0.002)
            spoke.apply_transform(T).apply_translation((0, s * 0.011, 0))
            parts.append(("aluminium", spoke))
    return parts


# --- assembly ---------------------------------------------------------------------------------


def link_parts() -> dict[str, list[tuple[str, trimesh.Trimesh]]]:
    """Every link with geometry -> its (material, mesh) parts in the link's own frame."""
    T0 = _zero_pose()
    world: Parts = {**_torso_parts(T0), **_head_parts(T0)}
    for side in SIDES:
        world.update(_arm_parts(T0, side))
    links = {name: _moved(parts, np.linalg.inv(T0[name])) for name, parts in world.items()}
    finger = _finger_parts()
    for side in SIDES:
        links[f"{side}_palm"] = _moved(_palm_parts(side), np.linalg.inv(_joint(f"{side}_palm")))
        for f, (suffix, parts) in itertools.product(_FINGERS, finger.items()):
            links[f"{side}_{f}{suffix}"] = parts
    design = BaseDesign()
    links["base_link"] = _chassis_parts(design)
    for corner in CORNERS:
        links[f"{corner}_leg"] = _leg_parts()
        links[f"{corner}_steer"] = _steer_parts(design)
        links[f"{corner}_wheel"] = _wheel_parts(design)
    missing = set(BODIES) - set(links)
    assert not missing, f"links without meshes: {sorted(missing)}"
    return {name: links[name] for name in sorted(links)}


def _merged(parts: list[Part]) -> dict[str, trimesh.Trimesh]:
    """Parts of one link concatenated per material, vertices rounded for reproducible files."""
    merged = {}
    for mat in sorted({m for m, _ in parts}):
        mesh = trimesh.util.concatenate([p for m, p in parts if m == mat])
        mesh = trimesh.Trimesh(np.round(mesh.vertices, _DECIMALS), mesh.faces, process=False)
        merged[mat] = mesh
    return merged


# --- collision hulls --------------------------------------------------------------------------


def _outer_hull(points: np.ndarray, max_vertices: int = MAX_HULL_VERTICES) -> trimesh.Trimesh:
    """Convex polytope with at most ``max_vertices`` that contains ``points``.

    Intersection of supporting planes of the exact hull, added greedily where the current
    polytope sticks out furthest; conservative by construction (it never cuts into the points).
    """
    exact = trimesh.convex.convex_hull(np.round(points, _DECIMALS))
    if len(exact.vertices) <= max_vertices:
        return exact
    verts, normals = exact.vertices, exact.face_normals
    offsets = (normals @ verts.T).max(axis=1)
    # start from the 14 planes of a box with cut corners, then refine with the hull's own faces
    dirs = np.vstack([np.eye(3), -np.eye(3), np.array(list(itertools.product((1, -1), repeat=3))) / np.sqrt(3)])
    planes = [(d, float((verts @ d).max())) for d in dirs]
    center = verts.mean(axis=0)
    best = _polytope(planes, center)
    while True:
        excess = normals @ best.vertices.T - offsets[:, None]
        worst = int(np.argmax(excess.max(axis=0)))
        if excess[:, worst].max() < 1e-5:
            return best
        cut = int(np.argmax(excess[:, worst]))
        trial = _polytope(planes + [(normals[cut], float(offsets[cut]))], center)
        if len(trial.vertices) > max_vertices:
            return best
        planes.append((normals[cut], float(offsets[cut])))
        best = trial


def _polytope(planes: list[tuple[np.ndarray, float]], interior: np.ndarray) -> trimesh.Trimesh:
    """Convex mesh of the intersection of half-spaces n . x <= d."""
    halfspaces = np.array([np.append(n, -d) for n, d in planes])
    corners = HalfspaceIntersection(halfspaces, interior).intersections
    return trimesh.convex.convex_hull(np.round(corners, _DECIMALS))


def _hulls(parts: dict[str, list[Part]]) -> dict[str, trimesh.Trimesh]:
    """One outer convex hull per link."""
    return {name: _outer_hull(np.vstack([m.vertices for _, m in p])) for name, p in parts.items()}


def collision_hulls() -> dict[str, trimesh.Trimesh]:
    """Every link with geometry -> a convex hull (<= 64 vertices) around its visual mesh, link frame."""
    return _hulls(link_parts())


# --- files ------------------------------------------------------------------------------------


def write_meshes(root: Path) -> list[Path]:
    """Write visual/<link>__<material>.stl and collision/<link>.stl under ``root``; return the paths."""
    root = Path(root)
    visual, collision = root / "visual", root / "collision"
    for folder in (visual, collision):
        folder.mkdir(parents=True, exist_ok=True)
        for stale in folder.glob("*.stl"):
            stale.unlink()
    parts = link_parts()
    written = []
    for name, link in parts.items():
        for mat, mesh in _merged(link).items():
            written.append(_write_stl(mesh, visual / f"{name}__{mat}.stl"))
    for name, hull in _hulls(parts).items():
        written.append(_write_stl(hull, collision / f"{name}.stl"))
    return written


def _write_stl(mesh: trimesh.Trimesh, path: Path) -> Path:
    """Binary STL (trimesh writes an all-zero header, so equal meshes give equal bytes)."""
    path.write_bytes(trimesh.exchange.stl.export_stl(mesh))
    return path


def main(argv: list[str] | None = None) -> None:
    """Regenerate the mesh files and print a one-line summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "meshes")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    paths = write_meshes(args.out)
    triangles = sum((p.stat().st_size - 84) // 50 for p in paths)
    size = sum(p.stat().st_size for p in paths)
    seconds = time.perf_counter() - start
    print(f"wrote {len(paths)} STL files ({triangles} triangles, {size / 1e6:.2f} MB) to {args.out} in {seconds:.1f} s")


if __name__ == "__main__":
    main()
