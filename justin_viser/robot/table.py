"""Rollin' Justin's upper body as numbers: kinematics, limits and inertias (the project's own table).

The numbers are facts about the real robot, taken from its public model; the layout and every
name other than the joints' are this project's.  Each joint rotates about the z axis of its own
frame, which sits at ``xyz`` / roll-pitch-yaw ``rpy`` (extrinsic x, y, z, radians) in the parent
link's frame.  Inertias are about the centre of mass, in the link frame:
(ixx, iyy, izz, ixy, ixz, iyz) in kg m^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SIDES = ("right", "left")  # the two arms, hands and TCPs, always in this order

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class JointRow:
    """One joint: a hinge about local z, or a weld when ``kind == "fixed"``."""

    name: str
    parent: str
    child: str
    xyz: Vec3
    rpy: Vec3
    kind: str = "hinge"
    lower_rad: float = 0.0
    upper_rad: float = 0.0
    effort_nm: float = 0.0


@dataclass(frozen=True)
class BodyRow:
    """Mass (kg), centre of mass (m, link frame) and inertia about it (kg m^2)."""

    mass_kg: float
    com: Vec3
    inertia: tuple[float, float, float, float, float, float]


def _hinge(name, parent, child, xyz, rpy, lower, upper, effort) -> JointRow:
    return JointRow(name, parent, child, xyz, rpy, "hinge", lower, upper, effort)


def _fixed(name, parent, child, xyz, rpy) -> JointRow:
    return JointRow(name, parent, child, xyz, rpy, "fixed")


def _body(mass, com, inertia) -> BodyRow:
    return BodyRow(mass, com, inertia)


# The kinematic tree from the chassis (``base_link``) up.  ``torso4_joint`` is passive and coupled,
# q4 = -(q2 + q3); each finger's 4th joint follows its 3rd 1:1 (see ``COUPLINGS``).
JOINTS: tuple[JointRow, ...] = (
    _hinge('torso1_joint', 'base_link', 'torso1', (0.0, 0.0, 0.6939), (0.0, 0.0, 0.0), -1.74533, 3.31613, 150.0),
    _hinge('torso2_joint', 'torso1', 'torso2', (0.0, 0.0, 0.0), (-1.57079, -1.57079, 0.0), -1.22173, 0.5236, 150.0),
    _hinge('torso3_joint', 'torso2', 'torso3', (0.3, 0.0, 0.0), (0.0, 0.0, 0.0), 0.174533, 2.33874, 150.0),
    _hinge('torso4_joint', 'torso3', 'torso4', (0.3, 0.0, 0.0), (0.0, 0.0, 0.0), -1.57, 0.0, 150.0),
    _hinge('head1_joint', 'torso4', 'head1', (0.235, 0.088, 0.0), (1.57079, 0.0, 1.57079), -0.785398, 0.785398, 150.0),
    _hinge('head2_joint', 'head1', 'head2', (0.0, 0.0, 0.0), (-1.57079, 0.0, 0.0), -0.436332, 0.785398, 150.0),
    _hinge('left_arm1_joint', 'torso4', 'left_arm1', (0.19, 0.088, 0.256), (-3.14159, 0.52359, 0.0), -2.96706, 2.96706, 150.0),
    _hinge('left_arm2_joint', 'left_arm1', 'left_arm2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -2.0944, 2.0944, 150.0),
    _hinge('left_arm3_joint', 'left_arm2', 'left_arm3', (0.0, -0.4, 0.0), (-2.87979, -1.57079, 1.30899), -2.96706, 2.96706, 150.0),
    _hinge('left_arm4_joint', 'left_arm3', 'left_arm4', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -2.0944, 2.0944, 150.0),
    _hinge('left_arm5_joint', 'left_arm4', 'left_arm5', (0.0, -0.39, 0.0), (-1.57079, 0.0, 0.0), -2.96706, 2.96706, 150.0),
    _hinge('left_arm6_joint', 'left_arm5', 'left_arm6', (0.0, 0.0, 0.0), (-0.71372, 1.57079, 0.85707), -0.785398, 1.39626, 150.0),
    _hinge('left_arm7_joint', 'left_arm6', 'left_arm7', (0.0, 0.0, 0.0), (-1.11887, -1.57079, -0.45192), -0.785398, 2.35619, 150.0),
    _fixed('left_palm_joint', 'left_arm7', 'left_palm', (0.0, 0.1011, 0.0), (1.57079, 0.0, 3.14159)),
    _fixed('left_1thumb_base_joint', 'left_arm7', 'left_1thumb_base', (-0.0504, 0.2029, -0.0462), (1.34429, 0.02834, 2.14927)),
    _hinge('left_1thumb1_joint', 'left_1thumb_base', 'left_1thumb1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('left_1thumb2_joint', 'left_1thumb1', 'left_1thumb2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('left_1thumb3_joint', 'left_1thumb2', 'left_1thumb3', (0.075, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('left_1thumb4_joint', 'left_1thumb3', 'left_1thumb4', (0.03999, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
    _fixed('left_2tip_base_joint', 'left_arm7', 'left_2tip_base', (0.0482, 0.2409, -0.0236), (-1.69632, -0.11527, 1.36803)),
    _hinge('left_2tip1_joint', 'left_2tip_base', 'left_2tip1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('left_2tip2_joint', 'left_2tip1', 'left_2tip2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('left_2tip3_joint', 'left_2tip2', 'left_2tip3', (0.075, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('left_2tip4_joint', 'left_2tip3', 'left_2tip4', (0.04, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
    _fixed('left_3middle_base_joint', 'left_arm7', 'left_3middle_base', (0.0469, 0.2353, 0.01629), (-1.69632, -0.11527, 1.36803)),
    _hinge('left_3middle1_joint', 'left_3middle_base', 'left_3middle1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('left_3middle2_joint', 'left_3middle1', 'left_3middle2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('left_3middle3_joint', 'left_3middle2', 'left_3middle3', (0.07499, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('left_3middle4_joint', 'left_3middle3', 'left_3middle4', (0.04, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
    _fixed('left_4ring_base_joint', 'left_arm7', 'left_4ring_base', (0.0374, 0.2299, 0.0623), (-1.69632, -0.11527, 1.36803)),
    _hinge('left_4ring1_joint', 'left_4ring_base', 'left_4ring1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('left_4ring2_joint', 'left_4ring1', 'left_4ring2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('left_4ring3_joint', 'left_4ring2', 'left_4ring3', (0.075, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('left_4ring4_joint', 'left_4ring3', 'left_4ring4', (0.04, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
    _hinge('right_arm1_joint', 'torso4', 'right_arm1', (0.19, 0.088, -0.256), (3.14159, 0.52359, 3.14159), -2.96706, 2.96706, 150.0),
    _hinge('right_arm2_joint', 'right_arm1', 'right_arm2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -2.0944, 2.0944, 150.0),
    _hinge('right_arm3_joint', 'right_arm2', 'right_arm3', (0.0, 0.4, 0.0), (0.35435, -1.57079, -1.92515), -2.96706, 2.96706, 150.0),
    _hinge('right_arm4_joint', 'right_arm3', 'right_arm4', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -2.0944, 2.0944, 150.0),
    _hinge('right_arm5_joint', 'right_arm4', 'right_arm5', (0.0, 0.39, 0.0), (1.57079, 0.0, -3.14159), -2.96706, 2.96706, 150.0),
    _hinge('right_arm6_joint', 'right_arm5', 'right_arm6', (0.0, 0.0, 0.0), (0.39796, -1.57079, 1.17283), -0.785398, 1.39626, 150.0),
    _hinge('right_arm7_joint', 'right_arm6', 'right_arm7', (0.0, 0.0, 0.0), (1.59992, 1.57079, 0.02912), -0.785398, 2.35619, 150.0),
    _fixed('right_palm_joint', 'right_arm7', 'right_palm', (0.0, 0.1011, 0.0), (1.57079, 0.0, 3.14159)),
    _fixed('right_1thumb_base_joint', 'right_arm7', 'right_1thumb_base', (-0.0504, 0.2029, 0.0462), (1.79407, -0.02832, 2.14923)),
    _hinge('right_1thumb1_joint', 'right_1thumb_base', 'right_1thumb1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('right_1thumb2_joint', 'right_1thumb1', 'right_1thumb2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('right_1thumb3_joint', 'right_1thumb2', 'right_1thumb3', (0.075, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('right_1thumb4_joint', 'right_1thumb3', 'right_1thumb4', (0.04, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
    _fixed('right_3middle_base_joint', 'right_arm7', 'right_3middle_base', (0.0469, 0.2353, -0.01629), (-1.44842, 0.11516, 1.36812)),
    _hinge('right_3middle1_joint', 'right_3middle_base', 'right_3middle1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('right_3middle2_joint', 'right_3middle1', 'right_3middle2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('right_3middle3_joint', 'right_3middle2', 'right_3middle3', (0.075, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('right_3middle4_joint', 'right_3middle3', 'right_3middle4', (0.04, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
    _fixed('right_4ring_base_joint', 'right_arm7', 'right_4ring_base', (0.0374, 0.2299, -0.0623), (-1.44842, 0.11516, 1.36812)),
    _hinge('right_4ring1_joint', 'right_4ring_base', 'right_4ring1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('right_4ring2_joint', 'right_4ring1', 'right_4ring2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('right_4ring3_joint', 'right_4ring2', 'right_4ring3', (0.075, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('right_4ring4_joint', 'right_4ring3', 'right_4ring4', (0.04, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
    _fixed('right_2tip_base_joint', 'right_arm7', 'right_2tip_base', (0.0482, 0.2409, 0.0236), (-1.44842, 0.11516, 1.36812)),
    _hinge('right_2tip1_joint', 'right_2tip_base', 'right_2tip1', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -0.523599, 0.523599, 3.5),
    _hinge('right_2tip2_joint', 'right_2tip1', 'right_2tip2', (0.0, 0.0, 0.0), (1.57079, 0.0, 0.0), -0.349066, 1.50098, 3.5),
    _hinge('right_2tip3_joint', 'right_2tip2', 'right_2tip3', (0.075, 0.0, 0.0), (0.0, 0.0, 0.0), -0.174533, 1.76278, 1.75),
    _hinge('right_2tip4_joint', 'right_2tip3', 'right_2tip4', (0.04, 0.0, 0.0), (0.0, 0.0, -1.57079), -0.174533, 1.76278, 1.75),
)

# Links without mass in the public model (each finger's first link, between two coincident
# joints) are absent here: they carry no inertia.
BODIES: dict[str, BodyRow] = {
    'base_link': _body(145.0, (-0.000282, -1.6e-05, 0.295663), (19.0, 21.0, 6.0, -3.0, -1.0, 0.0)),
    'torso1': _body(4.554854, (-0.063841, 0.0127, -0.032823), (0.029416, 0.02266, 0.029708, 0.001382, 0.006437, -0.001998)),
    'torso2': _body(5.470372, (0.218591, -0.01302, 0.006223), (0.034259, 0.094431, 0.072969, -0.00431, -0.001901, -0.001235)),
    'torso3': _body(2.925096, (0.153201, -0.022721, 0.001928), (0.021025, 0.051822, 0.038951, -0.000151, 8e-05, -0.000653)),
    'torso4': _body(5.759488, (0.053666, 0.013429, -0.000683), (0.039626, 0.041546, 0.025545, 0.004632, -7.9e-05, -0.001978)),
    'head1': _body(2.0, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)),
    'head2': _body(3.0, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)),
    'left_arm1': _body(2.6371, (0.0, -0.02029, 0.045943), (0.01711, 0.01682, 0.00452, 0.0, 0.0, -0.00165)),
    'left_arm2': _body(2.326193, (0.0, -0.11406, -0.016447), (0.01997, 0.00447, 0.01921, 0.0, 0.0, 0.00359)),
    'left_arm3': _body(2.293, (0.0, -0.018013, 0.05394), (0.01692, 0.01644, 0.00424, 0.0, 0.0, -0.00163)),
    'left_arm4': _body(2.203695, (0.0, -0.11374, -0.013669), (0.02052, 0.00451, 0.01972, 0.0, 0.0, 0.00372)),
    'left_arm5': _body(0.70101, (0.0, -0.021901, 0.10562), (0.00541, 0.00505, 0.0021, 0.0, 0.0, -0.0014)),
    'left_arm6': _body(1.6742, (0.0, 0.007256, 0.005791), (0.00324, 0.00308, 0.00297, 0.0, 0.0, 0.0)),
    'left_arm7': _body(0.27, (0.071939, 0.0, -0.023387), (0.00096, 0.00226, 0.00176, 0.0, 0.00083, 0.0)),
    'left_palm': _body(1.4, (0.0015, 0.0115, 0.1066), (0.034657, 0.01509, 0.008564, -0.004842, -0.001768, 0.001738)),
    'left_3middle_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_3middle2': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_3middle3': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_3middle4': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_4ring_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_4ring2': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_4ring3': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_4ring4': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_1thumb_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_1thumb2': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_1thumb3': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_1thumb4': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_2tip_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_2tip2': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_2tip3': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'left_2tip4': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_arm1': _body(2.6371, (0.0, 0.02029, -0.04594), (0.01711, 0.01682, 0.00452, 0.0, 0.0, -0.00165)),
    'right_arm2': _body(2.326193, (0.0, 0.11406, 0.01645), (0.01997, 0.00447, 0.01921, 0.0, 0.0, 0.00359)),
    'right_arm3': _body(2.293, (0.0, 0.01801, -0.05394), (0.01692, 0.01644, 0.00424, 0.0, 0.0, -0.00163)),
    'right_arm4': _body(2.203695, (0.0, 0.11374, 0.01367), (0.02052, 0.00451, 0.01972, 0.0, 0.0, 0.00372)),
    'right_arm5': _body(0.70101, (0.0, 0.0219, -0.10562), (0.00541, 0.00505, 0.0021, 0.0, 0.0, -0.0014)),
    'right_arm6': _body(1.6742, (0.0, -0.00726, -0.00579), (0.00324, 0.00308, 0.00297, 0.0, 0.0, 0.0)),
    'right_arm7': _body(0.27, (0.07194, 0.0, 0.02339), (0.00324, 0.00308, 0.00297, 0.0, 0.0, 0.0)),
    'right_palm': _body(1.4, (0.0015, -0.0115, 0.1066), (0.034657, 0.01509, 0.008564, -0.004842, -0.001768, 0.001738)),
    'right_3middle_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_3middle2': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_3middle3': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_3middle4': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_4ring_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_4ring2': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_4ring3': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_4ring4': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_1thumb_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_1thumb2': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_1thumb3': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_1thumb4': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_2tip_base': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_2tip2': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_2tip3': _body(0.03, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
    'right_2tip4': _body(0.05, (0.0, 0.0, 0.0), (0.1, 0.1, 0.1, 0.0, 0.0, 0.0)),
}

# The TCPs sit 0.13 m out of the palm along its z axis, where the public model has its tool frames.
TCP_PARENT = {"right_tcp": "right_palm", "left_tcp": "left_palm"}
TCP_OFFSET: Vec3 = (0.0, 0.0, 0.13)

# Passive joints as linear combinations of actuated ones: joint -> ((joint, factor), ...).
COUPLINGS: dict[str, tuple[tuple[str, float], ...]] = {
    "torso4_joint": (("torso2_joint", -1.0), ("torso3_joint", -1.0)),
    **{
        f"{side}_{finger}4_joint": ((f"{side}_{finger}3_joint", 1.0),)
        for side in SIDES
        for finger in ("1thumb", "2tip", "3middle", "4ring")
    },
}


def _solid_box_inertia(mass_kg: float, size_m: Vec3) -> tuple[float, float, float, float, float, float]:
    """Inertia of a uniform box about its centre, (ixx, iyy, izz, 0, 0, 0) in kg m^2."""
    x, y, z = size_m
    k = mass_kg / 12.0
    return (k * (y * y + z * z), k * (x * x + z * z), k * (x * x + y * y), 0.0, 0.0, 0.0)


# The public model fills some inertias with placeholders (1 kg m^2 on the 2-3 kg head links, 0.1 kg m^2
# on 30-50 g finger links: radii of gyration of 0.6-1.8 m on links of a few cm).  Kept, they would
# make the wrist and neck a flywheel; they are replaced by the inertia of a solid box of the link's
# size with the table's mass and centre of mass.
_PLACEHOLDER_SIZE_M: dict[str, Vec3] = {
    "head1": (0.10, 0.10, 0.10),
    "head2": (0.16, 0.22, 0.16),
    **{
        f"{side}_{finger}{part}": ((0.022, 0.022, 0.022) if part in ("_base", "2") else (0.045, 0.018, 0.018))
        for side in SIDES
        for finger in ("1thumb", "2tip", "3middle", "4ring")
        for part in ("_base", "2", "3", "4")
    },
}
for _name, _size in _PLACEHOLDER_SIZE_M.items():
    _row = BODIES[_name]
    BODIES[_name] = BodyRow(_row.mass_kg, _row.com, _solid_box_inertia(_row.mass_kg, _size))


def _physical(inertia: tuple[float, ...]) -> tuple[float, float, float, float, float, float]:
    """The inertia with its two smaller principal moments raised in proportion until A + B >= C."""
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    moments, axes = np.linalg.eigh(tensor)
    if moments[0] + moments[1] >= moments[2]:
        return tuple(float(v) for v in inertia)
    moments[:2] *= 1.001 * moments[2] / (moments[0] + moments[1])  # a hair inside, so rounding keeps it valid
    t = axes @ np.diag(moments) @ axes.T
    return (t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2])


# The public model's chassis and palms have inertias no rigid body can have (the triangle
# inequality of the principal moments fails by 1.5 % and 60 %); they are made physical.
for _name, _row in list(BODIES.items()):
    BODIES[_name] = BodyRow(_row.mass_kg, _row.com, _physical(_row.inertia))
