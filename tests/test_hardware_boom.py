"""Boom geometry: the emulator's MuJoCo rig and :func:`boom_to_planar` agree on where the foot
is, for any pivot height and mount angle; the leg stands upright at ``upright_height``; bad
geometry in the rig config is refused naming the field."""

import math

import mujoco
import numpy as np
import pytest

from leg_env.hardware.boom import BoomGeometry, boom_to_planar, planar_to_boom
from leg_env.hardware.config import load_rig_config
from leg_env.hardware.rig_model import RigPhysics
from leg_env.robot import foot_state_scalar, inverse_kinematics, load_robot
from leg_env.sim import standing_qpos
from leg_env.terrain import load_terrain

ROBOT = load_robot()
TERRAIN = load_terrain("paper-1")
GEOMETRIES = [  # (pivot height, upright height, mount)
    (0.35, 0.35, "rigid"),  # level boom at the hip: no mount angle
    (0.35, 0.25, "rigid"),
    (0.0, 0.25, "rigid"),  # pitch axis at the ground
    (0.0, 0.25, "roll"),
]


def _physics(pivot: float, upright: float, mount: str) -> RigPhysics:
    rig = load_rig_config(boom={"pivot_height": pivot, "upright_height": upright, "mount": mount})
    return RigPhysics(ROBOT, rig, TERRAIN, 0.001, boom=True)


def _foot_in_terrain(phys: RigPhysics) -> tuple[float, float]:
    """The foot centre's terrain coordinates in the model: R × its yaw angle, its height."""
    px, py, pz = phys.data.geom("foot").xpos
    return phys.rig.boom.radius * math.atan2(px, -py), pz


def _planar(geometry, q, v, tilt=None) -> tuple[float, float, float, float]:
    """boom_to_planar of the encoders (yaw, pitch, hip, knee) ``q`` (rad) and their rates ``v``."""
    angles = dict(zip(("yaw", "pitch", "q_hip", "q_knee"), map(float, q[:4]), strict=True))
    rates = dict(zip(("d_yaw", "d_pitch", "dq_hip", "dq_knee"), map(float, v[:4]), strict=True))
    return boom_to_planar(ROBOT, geometry, **angles, **rates, tilt=tilt)


def _planar_foot(phys: RigPhysics) -> tuple[float, float]:
    q, v, _, _ = phys.state()
    b = phys.rig.boom
    tilt = q[1] + q[4] - b.mount_angle if b.mount == "roll" else None
    x, z, _, _ = _planar(b.geometry, q, v, tilt)
    fx, fz = foot_state_scalar(ROBOT.links.thigh, ROBOT.links.shank, q[2], q[3])[:2]
    return x + fx, z + fz


@pytest.mark.parametrize("pivot,upright,mount", GEOMETRIES)
def test_planar_foot_is_the_models_foot(pivot, upright, mount):
    phys = _physics(pivot, upright, mount)
    rng = np.random.default_rng(1)
    for _ in range(20):
        yaw, pitch = rng.uniform(-0.5, 1.5), rng.uniform(-0.3, 0.6)
        hip, knee = rng.uniform(-1.0, 1.0), rng.uniform(0.3, 2.5)
        for adr, val in zip(phys._qadr, (yaw, pitch, hip, knee)):
            phys.data.qpos[adr] = val
        if phys._roll is not None:
            phys.data.qpos[phys._roll] = rng.uniform(-0.5, 0.5)
        mujoco.mj_forward(phys.model, phys.data)
        assert _planar_foot(phys) == pytest.approx(_foot_in_terrain(phys), abs=1e-9)


@pytest.mark.parametrize("pivot,upright,mount", GEOMETRIES)
def test_place_stands_the_leg_where_asked(pivot, upright, mount):
    """PLACE at the standing pose: the foot on the start point, the base where asked, and the
    leg's plane vertical when the base is at the upright height."""
    phys = _physics(pivot, upright, mount)
    x, z, hip, knee = standing_qpos(ROBOT, TERRAIN, 0.25)
    phys.place(x, z, hip, knee)
    q, v, _, _ = phys.state()
    b = phys.rig.boom
    tilt = q[1] + q[4] - b.mount_angle if mount == "roll" else None
    assert _planar(b.geometry, q, v, tilt)[:2] == pytest.approx((x, z), abs=1e-9)
    assert _foot_in_terrain(phys) == pytest.approx((TERRAIN.start, TERRAIN.start_height), abs=1e-9)
    up = phys.data.body("base").xmat.reshape(3, 3)[:, 2]  # the base's z axis in the world
    lean = math.degrees(math.acos(up[2]))
    if mount == "roll" or math.isclose(z, upright):
        assert lean == pytest.approx(0.0, abs=1e-6)
    else:  # a rigid leg leans by pitch - α
        assert lean == pytest.approx(abs(math.degrees(q[1] - b.mount_angle)), abs=1e-6)
        assert lean > 1.0


def test_mount_angle_is_the_pitch_at_the_upright_height():
    b = load_rig_config(boom={"pivot_height": 0.0, "upright_height": 0.25}).boom
    assert b.mount_angle == pytest.approx(math.asin(0.25 / 1.25))
    assert load_rig_config(boom={"pivot_height": 0.3, "upright_height": 0.3}).boom.mount_angle == 0


@pytest.mark.parametrize("alpha", [0.0, 0.2])
def test_planar_velocity_is_the_derivative_of_the_position(alpha):
    geo = BoomGeometry(1.25, 0.1, alpha)
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(10):
        q = rng.uniform([-0.5, -0.3, -1.0, 0.3], [1.5, 0.6, 1.0, 2.5])
        dq = rng.uniform(-3.0, 3.0, 4)
        plus = _planar(geo, q + h * dq, dq)[:2]
        minus = _planar(geo, q - h * dq, dq)[:2]
        numeric = (np.subtract(plus, minus) / (2 * h)).tolist()
        assert _planar(geo, q, dq)[2:] == pytest.approx(numeric, abs=1e-6)


@pytest.mark.parametrize("alpha", [0.0, -0.08, 0.2])
def test_planar_to_boom_inverts_boom_to_planar(alpha):
    geo = BoomGeometry(1.25, 0.0, alpha)
    for x, z, hip, knee in ((0.3, 0.25, 0.3, 1.2), (1.1, 0.8, -0.4, 0.9), (0.0, -0.1, 0.0, 2.0)):
        yaw, pitch = planar_to_boom(ROBOT, geo, x, z, hip, knee)
        got = _planar(geo, (yaw, pitch, hip, knee), (0.0,) * 4)[:2]
        assert got == pytest.approx((x, z), abs=1e-9)


@pytest.mark.parametrize(
    "boom,field",
    [
        ({"pivot_height": 0.0, "upright_height": 1.5}, "boom.upright_height 1.5"),
        ({"pivot_height": float("nan")}, "boom.pivot_height"),
        ({"upright_height": float("inf")}, "boom.upright_height"),
        ({"pivot_height": 0.0, "upright_height": 1.2}, "outside boom.pitch_stops_deg"),
    ],
)
def test_bad_geometry_is_refused_naming_the_field(boom, field):
    with pytest.raises(ValueError, match=field):
        load_rig_config(boom=boom)


@pytest.mark.parametrize(
    "physics,field",
    [
        (
            {"mount_stiffness": -600.0},
            "boom_physics.mount_stiffness must be > 0 N m/rad or null, found -600",
        ),
        ({"mount_stiffness": float("nan")}, "boom_physics.mount_stiffness"),
        ({"mount_damping": -0.5}, "boom_physics.mount_damping must be >= 0 N m s/rad, found -0.5"),
    ],
)
def test_bad_boom_physics_is_refused_naming_the_field(physics, field):
    with pytest.raises(ValueError, match=field):
        load_rig_config(boom_physics=physics)


def test_a_foot_on_flat_ground_pushes_straight_down_anywhere():
    """Flat ground along the arc is one convex piece per segment (up to a metre): a foot
    standing at the start or anywhere on it touches it with a vertical normal, never a seam's
    tilted edge."""
    phys = _physics(0.0, 0.25, "rigid")
    x0, z0, hip, knee = standing_qpos(ROBOT, TERRAIN, 0.25)
    for dx in np.linspace(-0.2, 0.25, 46):  # paper-1's first segment, every 1 cm
        phys.place(x0 + dx, z0 - 0.001, hip, knee)  # the foot 1 mm into the ground
        normals = [phys.data.contact[c].frame[:3] for c in range(phys.data.ncon)]
        assert len(normals) == 1
        assert abs(normals[0][2]) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("d", [-0.25, -0.15, 0.1, 0.15, 0.25])
def test_a_foot_off_the_base_lies_farther_from_the_yaw_axis_as_touchdown_reach_says(d):
    """The rigid leg's plane turns with the yaw: its point d ahead of or behind the base is
    d²/(2R cos α) farther from the yaw axis than the one under it (so a foot planted there
    slides radially that much as the base passes over it), and ``touchdown_reach`` inverts
    that slide into d."""
    phys = _physics(-0.012, 0.25, "rigid")
    b = phys.rig.boom

    def foot_radius(dx: float) -> float:
        for adr, val in zip(phys._qadr, (0.3, b.mount_angle)):  # the leg upright
            phys.data.qpos[adr] = val
        phys.data.qpos[phys._qadr[2:]] = inverse_kinematics(ROBOT, np.array([dx, -0.25]))
        mujoco.mj_forward(phys.model, phys.data)
        return float(np.hypot(*phys.data.geom("foot").xpos[:2]))

    slide = foot_radius(d) - foot_radius(0.0)
    assert slide == pytest.approx(d**2 / (2 * b.radius * math.cos(b.mount_angle)), rel=0.02)
    assert b.geometry.touchdown_reach(slide) == pytest.approx(abs(d), rel=0.01)


def test_rigid_mount_gives_a_fraction_of_a_degree_and_the_projection_holds():
    """The bundled rig's rigid mount is a stiff hinge about the tangent (the tube's bending):
    the leg standing on its PD-held joints flexes it (under its weight and the boom's), by less
    than a quarter of a degree, the planted foot stays where it is, and the rigid projection,
    which does not see the flex, still finds the foot within a millimetre."""
    rig = load_rig_config()
    assert rig.boom.mount == "rigid" and rig.boom_physics.mount_stiffness is not None
    phys = RigPhysics(ROBOT, rig, TERRAIN, 0.001, boom=True)
    flex = phys.model.joint("mount_flex")
    x, z, hip, knee = standing_qpos(ROBOT, TERRAIN, 0.25)
    phys.place(x, z, hip, knee)
    foot0 = phys.data.geom("foot").xpos.copy()
    angles = []
    for _ in range(300):
        q, v, _, _ = phys.state()
        phys.step(20.0 * (hip - q[2]) - 0.3 * v[2], 20.0 * (knee - q[3]) - 0.3 * v[3])
        angles.append(phys.data.qpos[flex.qposadr[0]])
    assert 1e-5 < max(np.abs(angles)) < math.radians(0.25)
    radial = np.hypot(*phys.data.geom("foot").xpos[:2]) - np.hypot(*foot0[:2])
    assert abs(radial) < 5e-4  # the foot does not slide across the plane
    assert _planar_foot(phys) == pytest.approx(_foot_in_terrain(phys), abs=1e-3)
    perfectly_rigid = load_rig_config(boom_physics={"mount_stiffness": None})
    model = RigPhysics(ROBOT, perfectly_rigid, TERRAIN, 0.001, boom=True).model
    assert all(model.joint(j).name != "mount_flex" for j in range(model.njnt))
