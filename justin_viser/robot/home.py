"""Justin's home configuration, as in the paper's Fig. 5 (left).

Torso leaning slightly forward, elbows down beside the body and bent by about 100 degrees, the
TCPs 0.70 m in front of the base and 0.22 m either side of the middle at 1.10 m height, the
fingers pointing forward and a little inward and down, gently curled.  The arm angles are the
inverse-kinematics solution with the lowest elbow among those keeping >= 0.35 rad from every joint
limit; the two arms' kinematics are mirror images, so the same angles mirror the pose.  Passive
coupled joints are derived.
"""

from .table import SIDES

_ARM = (-0.084, -1.728, -0.33, 1.709, -0.738, 0.189, 0.243)
_FINGER_CURL = (0.0, 0.35, 0.35)  # abduction, proximal, medial (the distal one follows the medial)

HOME_JOINTS: dict[str, float] = {
    "torso2_joint": -0.35,
    "torso3_joint": 0.95,
    "head2_joint": 0.35,
    **{f"{side}_arm{i + 1}_joint": a for side in SIDES for i, a in enumerate(_ARM)},
    **{
        f"{side}_{finger}{i + 1}_joint": c
        for side in SIDES
        for finger in ("1thumb", "2tip", "3middle", "4ring")
        for i, c in enumerate(_FINGER_CURL)
    },
}
