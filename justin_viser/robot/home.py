"""Justin's home configuration, as in the paper's Fig. 5 (left).

Torso leaning slightly forward, elbows bent by about 90 degrees, the TCPs 0.78 m in front of the
base and 0.24 m either side of the middle at 1.15 m height, the fingers pointing forward and a
little inward and down, the fingers gently curled.  The arm angles are one inverse-kinematics
solution chosen for its distance to the joint limits (>= 0.49 rad); the two arms' kinematics are
mirror images, so the same angles mirror the pose.  Passive coupled joints are derived.
"""

_ARM = (0.176, -1.475, -0.448, 1.602, 0.281, 0.254, -0.057)
_FINGER_CURL = (0.0, 0.35, 0.35)  # abduction, proximal, medial (the distal one follows the medial)

HOME_JOINTS: dict[str, float] = {
    "torso2_joint": -0.35,
    "torso3_joint": 0.95,
    "head2_joint": 0.35,
    **{f"{side}_arm{i + 1}_joint": a for side in ("right", "left") for i, a in enumerate(_ARM)},
    **{
        f"{side}_{finger}{i + 1}_joint": c
        for side in ("right", "left")
        for finger in ("1thumb", "2tip", "3middle", "4ring")
        for i, c in enumerate(_FINGER_CURL)
    },
}
