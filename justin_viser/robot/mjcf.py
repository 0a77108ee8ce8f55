"""Generate Justin's MJCF, the one description the plant, the controller's model and the view load.

``build_mjcf(mesh_dir)`` turns the upper-body table (``table.py``) and the platform design
(``base_design.py``) into MuJoCo XML: bodies 1:1 with the table's links, hinge joints with the
table's limits, torque motors with its efforts, the couplings as a tendon and joint equalities,
position servos for the neck, legs and steering, velocity servos for the wheels and for the
platform's planar coordinates (Assumption 1), and one convex-hull collision geom per link.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from . import table
from .base_design import BASE_HEIGHT_M, CORNERS, BaseDesign


@dataclass(frozen=True)
class PlantParams:
    """Servo gains and drive-train constants of the simulated robot (SI units)."""

    timestep_s: float = 0.001
    finger_armature_kgm2: float = 2e-3  # reflected rotor inertia keeps the 30 g finger links stable at 1 kHz
    finger_damping_nms: float = 0.02
    neck_kp_nm_per_rad: float = 60.0
    neck_kv_nms: float = 3.0
    leg_kp_n_per_m: float = 5000.0
    leg_kv_ns_per_m: float = 300.0
    steer_kp_nm_per_rad: float = 20.0
    steer_kv_nms: float = 0.5
    wheel_kv_nms: float = 1.0
    base_kv_linear_ns_per_m: float = 1.0e6
    base_kv_yaw_nms: float = 1.0e5
    base_position_time_constant_s: float = 0.05  # odometry loop closing the drift of the velocity servos
    coupling_solref: tuple[float, float] = (0.002, 1.0)  # stiff equalities: the couplings are gears
    coupling_solimp: tuple[float, float, float] = (0.99, 0.9999, 0.001)
    # The constraints are the nine coupling equalities and the odd contact: MuJoCo's dual PGS solver holds them
    # as tightly as Newton here (coupling error ~4e-6 rad either way) and spares the sparse Hessian
    # factorization each step, a shorter mj_step (docs/performance.md).
    solver: str = "PGS"


# Collision classes: robot links touch each other, the floor and obstacles; the platform's legs,
# forks and wheels touch obstacles only (the base is servoed kinematically, so wheel-floor contact
# would only add friction the real platform controller compensates).
OBSTACLE_SLOTS = 8  # run-time obstacles: hidden mocap bodies, each with a box and a cylinder geom
OBSTACLE_GROUP = 4  # geom group the time-of-flight rays see
_ROBOT = {"contype": "1", "conaffinity": "1"}
_UNDERCARRIAGE = {"contype": "4", "conaffinity": "4"}
_FLOOR = {"contype": "2", "conaffinity": "1"}
OBSTACLE_COLLISION = {"contype": "2", "conaffinity": "5"}


def _fmt(values) -> str:
    return " ".join(f"{float(v):.12g}" for v in np.atleast_1d(values))


def rpy_to_wxyz(rpy) -> np.ndarray:
    """Roll-pitch-yaw (R = Rz Ry Rx) as a unit quaternion, scalar first."""
    return Rotation.from_euler("xyz", rpy).as_quat(scalar_first=True)


def _is_finger(name: str) -> bool:
    return any(f in name for f in ("thumb", "tip", "middle", "ring"))


def _add_inertial(body: ET.Element, link: str) -> None:
    row = table.BODIES.get(link)
    if row is None:
        return
    ixx, iyy, izz, ixy, ixz, iyz = row.inertia
    ET.SubElement(
        body,
        "inertial",
        pos=_fmt(row.com),
        mass=_fmt(row.mass_kg),
        fullinertia=_fmt((ixx, iyy, izz, ixy, ixz, iyz)),
    )


def _add_geoms(body: ET.Element, link: str, mesh_dir: Path, collision: dict[str, str]) -> None:
    for path in sorted((mesh_dir / "visual").glob(f"{link}__*.stl")):
        material = path.stem.split("__", 1)[1]
        ET.SubElement(body, "geom", name=path.stem, mesh=path.stem, material=material, **{"class": "visual"})
    if (mesh_dir / "collision" / f"{link}.stl").exists():
        ET.SubElement(body, "geom", name=f"{link}_hull", mesh=f"{link}_hull", **{"class": "hull"}, **collision)


def _upper_body(parent: ET.Element, link: str, mesh_dir: Path, p: PlantParams) -> None:
    """Append the table's links below ``link`` (depth first, in table order)."""
    for row in (r for r in table.JOINTS if r.parent == link):
        body = ET.SubElement(parent, "body", name=row.child, pos=_fmt(row.xyz), quat=_fmt(rpy_to_wxyz(row.rpy)))
        if row.kind == "hinge":
            attrs = {"name": row.name, "axis": "0 0 1", "range": _fmt((row.lower_rad, row.upper_rad))}
            if _is_finger(row.name):
                attrs |= {"armature": _fmt(p.finger_armature_kgm2), "damping": _fmt(p.finger_damping_nms)}
            ET.SubElement(body, "joint", **attrs)
        _add_inertial(body, row.child)
        _add_geoms(body, row.child, mesh_dir, _ROBOT)
        for tcp, palm in table.TCP_PARENT.items():
            if palm == row.child:
                ET.SubElement(body, "site", name=tcp, pos=_fmt(table.TCP_OFFSET), size="0.01", rgba="1 0.3 0.1 1")
        _upper_body(body, row.child, mesh_dir, p)


def _platform(world: ET.Element, mesh_dir: Path, d: BaseDesign, p: PlantParams) -> ET.Element:
    """The chassis on its planar joints, and the four legs with steering forks and wheels."""
    base = ET.SubElement(world, "body", name="base_link", pos=_fmt((0, 0, BASE_HEIGHT_M)))
    ET.SubElement(base, "joint", name="base_x", type="slide", axis="1 0 0", limited="false")
    ET.SubElement(base, "joint", name="base_y", type="slide", axis="0 1 0", limited="false")
    ET.SubElement(base, "joint", name="base_yaw", type="hinge", axis="0 0 1", limited="false")
    row = table.BODIES["base_link"]
    scale = d.chassis_mass_kg / row.mass_kg  # the table's base is the whole platform; legs and wheels take their share
    ET.SubElement(
        base,
        "inertial",
        pos=_fmt(row.com),
        mass=_fmt(d.chassis_mass_kg),
        fullinertia=_fmt([scale * i for i in row.inertia]),
    )
    _add_geoms(base, "base_link", mesh_dir, _ROBOT)
    wheel_z = -BASE_HEIGHT_M + d.wheel_radius_m - d.leg_height_m
    r, w = d.wheel_radius_m, d.wheel_width_m
    for corner in CORNERS:
        root, u = d.leg_root(corner), d.leg_direction(corner)
        yaw = float(np.arctan2(u[1], u[0]))
        leg = ET.SubElement(
            base, "body", name=f"{corner}_leg", pos=_fmt((*root, d.leg_height_m)), quat=_fmt(rpy_to_wxyz((0, 0, yaw)))
        )
        ET.SubElement(leg, "joint", name=f"{corner}_leg_joint", type="slide", axis="1 0 0", range=_fmt(d.leg_travel_m))
        ET.SubElement(leg, "inertial", pos="-0.1 0 0", mass=_fmt(d.leg_mass_kg), diaginertia="0.002 0.03 0.03")
        _add_geoms(leg, f"{corner}_leg", mesh_dir, _UNDERCARRIAGE)
        steer = ET.SubElement(leg, "body", name=f"{corner}_steer", quat=_fmt(rpy_to_wxyz((0, 0, -yaw))))
        ET.SubElement(steer, "joint", name=f"{corner}_steer_joint", axis="0 0 1", limited="false")
        ET.SubElement(
            steer,
            "inertial",
            pos=_fmt((0, 0, wheel_z / 2)),
            mass=_fmt(d.steer_mass_kg),
            diaginertia="0.002 0.002 0.001",
        )
        _add_geoms(steer, f"{corner}_steer", mesh_dir, _UNDERCARRIAGE)
        wheel = ET.SubElement(steer, "body", name=f"{corner}_wheel", pos=_fmt((0, 0, wheel_z)))
        ET.SubElement(wheel, "joint", name=f"{corner}_wheel_joint", axis="0 1 0", limited="false")
        m = d.wheel_mass_kg
        axial, radial = m * r * r / 2, m * (3 * r * r + w * w) / 12
        ET.SubElement(wheel, "inertial", pos="0 0 0", mass=_fmt(m), diaginertia=_fmt((radial, axial, radial)))
        _add_geoms(wheel, f"{corner}_wheel", mesh_dir, _UNDERCARRIAGE)
    return base


def _obstacle_slots(world: ET.Element) -> None:
    """Parked, invisible, non-colliding obstacle bodies; the plant shapes and enables them at run time."""
    for k in range(OBSTACLE_SLOTS):
        body = ET.SubElement(world, "body", name=f"obstacle{k}", mocap="true", pos=f"{k} 0 -10")
        for shape, size in (("box", "0.1 0.1 0.1"), ("cylinder", "0.1 0.1")):
            ET.SubElement(
                body,
                "geom",
                name=f"obstacle{k}_{shape}",
                type=shape,
                size=size,
                group=str(OBSTACLE_GROUP),
                contype="0",
                conaffinity="0",
                rgba="0.85 0.45 0.15 0",
                friction="0.6 0.005 0.0001",
            )


def _hand_links(side: str) -> set[str]:
    """The palm and all finger links of one hand (they are excluded from colliding with each other)."""
    names = {f"{side}_palm", f"{side}_arm7"}
    names |= {r.child for r in table.JOINTS if r.child.startswith(side) and _is_finger(r.child)}
    return names


def _excluded_pairs() -> list[tuple[str, str]]:
    """Link pairs that never collide: moving links at most two joints apart (their joint rings
    coincide), links welded to them, and any two links of one hand."""
    parent = {r.child: r.parent for r in table.JOINTS}
    welded = {r.child for r in table.JOINTS if r.kind == "fixed"}

    def mover(link: str) -> str:
        while link in welded:
            link = parent[link]
        return link

    def chain(link: str) -> list[str]:
        out = [mover(link)]
        while out[-1] in parent:
            out.append(mover(parent[out[-1]]))
        return out

    links = sorted(set(parent) | {"base_link"})
    pairs = set()
    for i, a in enumerate(links):
        for b in links[i + 1 :]:
            ca, cb = chain(a), chain(b)
            if ca[0] in cb[:3] or cb[0] in ca[:3]:
                pairs.add((a, b))
    for side in table.SIDES:
        hand = sorted(_hand_links(side))
        pairs |= {(a, b) for i, a in enumerate(hand) for b in hand[i + 1 :]}
    # The pan-tilt head sits between the shoulder housings on the chest: its hull may graze them.
    pairs |= {(f"head{h}", f"{side}_arm1") for h in (1, 2) for side in ("left", "right")}
    for corner in CORNERS:  # a leg, its fork and its wheel nest into each other and into the chassis
        group = ["base_link", f"{corner}_leg", f"{corner}_steer", f"{corner}_wheel"]
        pairs |= {(a, b) for i, a in enumerate(group) for b in group[i + 1 :]}
    return sorted(pairs)


def _actuators(root: ET.Element, d: BaseDesign, p: PlantParams) -> None:
    act = ET.SubElement(root, "actuator")
    coupled = set(table.COUPLINGS)
    for row in table.JOINTS:
        if row.kind != "hinge" or row.name in coupled:
            continue
        if row.name.startswith("head"):
            ET.SubElement(
                act,
                "position",
                name=row.name,
                joint=row.name,
                kp=_fmt(p.neck_kp_nm_per_rad),
                kv=_fmt(p.neck_kv_nms),
                ctrlrange=_fmt((row.lower_rad, row.upper_rad)),
                forcerange=_fmt((-row.effort_nm, row.effort_nm)),
            )
        else:
            ET.SubElement(act, "motor", name=row.name, joint=row.name, ctrlrange=_fmt((-row.effort_nm, row.effort_nm)))
    # Stiff velocity servos (implicit in the integrator): the platform realizes the commanded
    # velocity within a fraction of a step, a kinematic base as in Assumption 1.
    for name, kv in (
        ("base_x", p.base_kv_linear_ns_per_m),
        ("base_y", p.base_kv_linear_ns_per_m),
        ("base_yaw", p.base_kv_yaw_nms),
    ):
        _servo(act, "velocity", name, kv=_fmt(kv), ctrllimited="false")
    for corner in CORNERS:
        leg_gains = {"kp": _fmt(p.leg_kp_n_per_m), "kv": _fmt(p.leg_kv_ns_per_m)}
        _servo(act, "position", f"{corner}_leg_joint", **leg_gains, ctrlrange=_fmt(d.leg_travel_m))
    for corner in CORNERS:
        steer_gains = {"kp": _fmt(p.steer_kp_nm_per_rad), "kv": _fmt(p.steer_kv_nms)}
        _servo(act, "position", f"{corner}_steer_joint", **steer_gains, ctrllimited="false")
        _servo(act, "velocity", f"{corner}_wheel_joint", kv=_fmt(p.wheel_kv_nms), ctrllimited="false")


def _servo(act: ET.Element, kind: str, joint: str, **attributes: str) -> None:
    """A MuJoCo actuator named after the joint it drives."""
    ET.SubElement(act, kind, name=joint, joint=joint, **attributes)


def _couplings(root: ET.Element, p: PlantParams) -> None:
    """Passive joints follow the actuated ones: a fixed tendon held at zero, and joint equalities."""
    tendon = ET.SubElement(root, "tendon")
    equality = ET.SubElement(root, "equality")
    solver = {"solref": _fmt(p.coupling_solref), "solimp": _fmt(p.coupling_solimp)}
    for passive, terms in table.COUPLINGS.items():
        if len(terms) == 1 and terms[0][1] == 1.0:
            ET.SubElement(equality, "joint", joint1=passive, joint2=terms[0][0], polycoef="0 1 0 0 0", **solver)
            continue
        name = passive.removesuffix("_joint") + "_coupling"
        fixed = ET.SubElement(tendon, "fixed", name=name)
        ET.SubElement(fixed, "joint", joint=passive, coef="1")
        for joint, factor in terms:
            ET.SubElement(fixed, "joint", joint=joint, coef=_fmt(-factor))
        ET.SubElement(equality, "tendon", tendon1=name, polycoef="0 0 0 0 0", **solver)


def _assets(root: ET.Element, mesh_dir: Path) -> None:
    from .meshes import MATERIALS

    asset = ET.SubElement(root, "asset")
    ET.SubElement(
        asset,
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        width="512",
        height="512",
        rgb1="0.82 0.84 0.86",
        rgb2="0.74 0.76 0.79",
    )
    ET.SubElement(asset, "material", name="floor", texture="grid", texrepeat="8 8", reflectance="0.05")
    for name, rgba in MATERIALS.items():
        ET.SubElement(asset, "material", name=name, rgba=_fmt(rgba), specular="0.4", shininess="0.4")
    for path in sorted((mesh_dir / "visual").glob("*.stl")):
        ET.SubElement(asset, "mesh", name=path.stem, file=str(path.resolve()))
    for path in sorted((mesh_dir / "collision").glob("*.stl")):
        ET.SubElement(asset, "mesh", name=f"{path.stem}_hull", file=str(path.resolve()))


def without_visuals(xml: str) -> str:
    """The same MJCF without its visual-only geoms and their meshes: what the plant simulates.

    Bodies, joints, inertias, hulls and actuators are untouched; MuJoCo would otherwise pose the
    150 visual geoms every step for no one (the browser draws the STL files itself; what that costs a step:
    docs/performance.md).
    """
    root = ET.fromstring(xml)
    visual_meshes = set()
    for parent in root.iter():
        for geom in [g for g in parent if g.tag == "geom" and g.get("class") == "visual"]:
            visual_meshes.add(geom.get("mesh"))
            parent.remove(geom)
    asset = root.find("asset")
    for mesh in [m for m in asset if m.tag == "mesh" and m.get("name") in visual_meshes]:
        asset.remove(mesh)
    return ET.tostring(root, encoding="unicode")


def build_mjcf(mesh_dir: Path, design: BaseDesign = BaseDesign(), params: PlantParams = PlantParams()) -> str:
    """The robot and an empty floor as MJCF text."""
    root = ET.Element("mujoco", model="rollin_justin")
    ET.SubElement(
        root,
        "compiler",
        angle="radian",
        autolimits="true",
        inertiafromgeom="false",
        boundmass="1e-6",
        boundinertia="1e-10",
    )
    ET.SubElement(root, "option", timestep=_fmt(params.timestep_s), integrator="implicitfast", solver=params.solver)
    ET.SubElement(root, "visual").append(ET.Element("global", offwidth="1280", offheight="960"))
    defaults = ET.SubElement(root, "default")
    geom_defaults = {
        "visual": {"type": "mesh", "contype": "0", "conaffinity": "0", "group": "2"},
        "hull": {
            "type": "mesh",
            "group": "3",
            "rgba": "0.9 0.3 0.3 0.25",
            "condim": "3",
            "friction": "0.6 0.005 0.0001",
        },
    }
    for name, attributes in geom_defaults.items():
        ET.SubElement(ET.SubElement(defaults, "default", **{"class": name}), "geom", **attributes)
    _assets(root, mesh_dir)
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", name="sun", pos="0 0 4", dir="0 0 -1", directional="true", diffuse="0.7 0.7 0.7")
    ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 0.05", material="floor", **_FLOOR)
    base = _platform(world, mesh_dir, design, params)
    _upper_body(base, "base_link", mesh_dir, params)
    _obstacle_slots(world)
    contact = ET.SubElement(root, "contact")
    for a, b in _excluded_pairs():
        ET.SubElement(contact, "exclude", body1=a, body2=b)
    _couplings(root, params)
    _actuators(root, design, params)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")
