"""Record TCP poses of the public Rollin' Justin URDF at random configurations, as test data.

Run by a developer who has the public model (it is not part of this project), e.g.
``python scripts/make_fk_reference.py ../shared/reference/rollin_justin.urdf``; the test
``tests/test_fk_reference.py`` then checks the project's own description against these numbers.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

OUT = Path(__file__).resolve().parents[1] / "tests" / "data" / "public_model_tcp_fk.npz"
TOOL_FRAMES = {"right": "r_gripper_tool_frame", "left": "l_gripper_tool_frame"}


def main(urdf: str, samples: int = 200) -> None:
    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    rng = np.random.default_rng(7)
    names = [model.names[j] for j in range(1, model.njoints)]
    base = model.getFrameId("base_link")
    configs, poses = [], {s: [] for s in TOOL_FRAMES}
    for _ in range(samples):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        pin.framesForwardKinematics(model, data, q)
        for side, frame in TOOL_FRAMES.items():
            poses[side].append((data.oMf[base].inverse() * data.oMf[model.getFrameId(frame)]).homogeneous)
        configs.append(q)
    np.savez_compressed(
        OUT,
        joint_names=np.array(names),
        q=np.array(configs),
        right=np.array(poses["right"]),
        left=np.array(poses["left"]),
    )
    print(f"wrote {OUT} ({samples} configurations)")


if __name__ == "__main__":
    main(sys.argv[1])
