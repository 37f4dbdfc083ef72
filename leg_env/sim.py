"""MuJoCo model of the boom-mounted leg on a terrain, and the ``MujocoIO`` backend.

The model is generated with :class:`mujoco.MjSpec` from :class:`RobotParams` and
:class:`Terrain` (a new terrain is a new model, quick to compile):

* the base slides in x and z (``slide_x``, ``slide_z``) and never rotates — the boom holds it;
* ``hip`` and ``knee`` hinge about -y (positive angle swings the link forward, as in
  :mod:`leg_env.robot`), driven by torque motors limited to the torque limits;
* the foot is a sphere; a ``touch`` sensor on it gives the contact signal;
* each terrain segment is a solid prism from its surface down to below the lowest point, so
  gaps are open pits and different heights make vertical walls. Each prism is offset along its
  normal by the foot radius: the foot *centre* then rests exactly on the YAML surface, on flat
  and sloped segments alike, which is what the kinematics and the planner call the foot.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from leg_env.backend import IOBackend, Sensors
from leg_env.env_config import OFFSCREEN_PX
from leg_env.robot import GRAVITY, RobotParams, inverse_kinematics
from leg_env.terrain import Terrain

_new_sensors = tuple.__new__

PIT_DEPTH = 0.5
"""m below the lowest segment point where the prisms end and the pit floor lies."""
TERRAIN_WIDTH = 0.3
"""m, y-extent of the terrain prisms (the leg moves in the x–z plane only)."""
CONTACT_SOLREF = (0.004, 1.0)
"""Contact time constant (s) and damping ratio: stiff, non-bouncy ground at a 1 ms step."""


@dataclass(frozen=True)
class ModelIds:
    """Indices into the compiled model that the backend reads (touch sensor, foot geom)."""

    touch: int
    foot_geom: int


def build_spec(robot: RobotParams, terrain: Terrain, timestep: float) -> mujoco.MjSpec:
    """MjSpec of the leg standing on ``terrain`` (see the module docstring)."""
    spec = new_spec(robot, terrain, timestep)
    add_terrain(spec, terrain, robot.foot_radius)
    add_leg(spec, robot)
    return spec


def new_spec(robot: RobotParams, terrain: Terrain, timestep: float) -> mujoco.MjSpec:
    """An empty MjSpec with the options every legjump model shares (the emulated rig's too)."""
    spec = mujoco.MjSpec()
    spec.modelname = f"legjump-{terrain.name}"
    spec.compiler.degree = False  # all angles below are radians
    spec.option.timestep = timestep
    spec.option.gravity = [0.0, 0.0, -GRAVITY]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.visual.global_.offwidth, spec.visual.global_.offheight = OFFSCREEN_PX
    return spec


@dataclass(frozen=True)
class Arc:
    """Lays the terrain along a horizontal arc around the z axis (the emulated boom rig):
    terrain x becomes the angle x / ``radius`` (0 on the -y axis, growing towards +x); y spans
    ``radius`` ± ``half_width``. A sloped segment (a helical ramp on the arc) is cut into
    pieces of at most ``piece`` m of arc; a flat one into as few pieces of at most
    ``flat_piece`` m as it takes, each one convex annular sector whose arcs are polygons of
    ``piece`` m sides: a seam between two pieces has an edge that a foot standing on it
    touches with a tilted normal (up to 15 deg 3 mm from the seam at 1 mm penetration)."""

    radius: float
    half_width: float
    piece: float
    flat_piece: float

    def point(self, x: float, r: float, z: float) -> tuple[float, float, float]:
        a = x / self.radius
        return (r * math.sin(a), -r * math.cos(a), z)


def add_terrain(
    spec: mujoco.MjSpec, terrain: Terrain, lower: float, arc: Arc | None = None
) -> None:
    """Terrain prisms (straight, or along ``arc``) and the pit floor (see the module docstring)."""
    world = spec.worldbody
    sky = spec.add_texture()
    sky.name = "sky"
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.rgb1 = [0.75, 0.85, 0.95]
    sky.rgb2 = [0.35, 0.45, 0.6]
    sky.width = sky.height = 256
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    light = world.add_light()
    light.pos = [0.5, -1.0, 2.5]
    light.dir = [0.0, 0.4, -1.0]
    ground = spec.add_material()
    ground.name = "ground"
    ground.rgba = [0.55, 0.5, 0.45, 1.0]
    pit = spec.add_material()
    pit.name = "pit"
    pit.rgba = [0.15, 0.15, 0.18, 1.0]
    z_bottom = terrain.z_range[0] - PIT_DEPTH - lower
    w = TERRAIN_WIDTH / 2
    for i, s in enumerate(terrain.segments):
        drop = lower / math.cos(s.angle)  # the normal offset r, measured vertically
        top0, top1 = s.z0 - drop, s.z1 - drop
        if arc is not None:
            _add_arc_segment(spec, i, s, top0, top1, z_bottom, arc)
            continue
        geom = world.add_geom()
        geom.name = f"segment{i}"
        if top0 == top1:  # flat: a box (analytic collisions, the fast path)
            geom.type = mujoco.mjtGeom.mjGEOM_BOX
            geom.size = [(s.x1 - s.x0) / 2, w, (top0 - z_bottom) / 2]
            geom.pos = [(s.x0 + s.x1) / 2, 0.0, (top0 + z_bottom) / 2]
        else:  # sloped: a convex prism with vertical ends
            mesh = spec.add_mesh()
            mesh.name = f"segment{i}"
            mesh.uservert = [
                *(s.x0, -w, top0),
                *(s.x1, -w, top1),
                *(s.x1, -w, z_bottom),
                *(s.x0, -w, z_bottom),
                *(s.x0, w, top0),
                *(s.x1, w, top1),
                *(s.x1, w, z_bottom),
                *(s.x0, w, z_bottom),
            ]
            geom.type = mujoco.mjtGeom.mjGEOM_MESH
            geom.meshname = mesh.name
        geom.material = "ground"
        geom.contype, geom.conaffinity = 1, 2
        geom.solref = list(CONTACT_SOLREF)
    x0, x1 = terrain.x_range
    floor = world.add_geom()
    floor.name = "pit_floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    if arc is None:
        floor.pos = [(x0 + x1) / 2, 0.0, z_bottom]
        floor.size = [(x1 - x0) / 2 + 1.0, 1.0, 0.1]
    else:
        floor.pos = [0.0, 0.0, z_bottom]
        floor.size = [arc.radius + arc.half_width + 1.0] * 2 + [0.1]
    floor.material = "pit"
    floor.contype, floor.conaffinity = 1, 2
    floor.solref = list(CONTACT_SOLREF)


def _add_arc_segment(spec, i, s, top0, top1, z_bottom, arc: Arc) -> None:
    """Segment ``i`` as convex pieces along the arc, their ends on radial lines (a flat
    piece: the convex hull of its annular sector, whose inner chord lies inside the arc)."""
    flat = top0 == top1
    n = max(1, math.ceil((s.x1 - s.x0) / (arc.flat_piece if flat else arc.piece)))
    r_in, r_out = arc.radius - arc.half_width, arc.radius + arc.half_width
    for k in range(n):
        xa = s.x0 + (s.x1 - s.x0) * k / n
        xb = s.x0 + (s.x1 - s.x0) * (k + 1) / n
        za = top0 + (top1 - top0) * k / n
        zb = top0 + (top1 - top0) * (k + 1) / n
        mesh = spec.add_mesh()
        mesh.name = f"segment{i}_{k}"
        sides = max(1, math.ceil((xb - xa) / arc.piece)) if flat else 1
        verts = []
        for j in range(sides + 1):
            x, z = xa + (xb - xa) * j / sides, za + (zb - za) * j / sides
            for r in (r_in, r_out):
                verts += [*arc.point(x, r, z), *arc.point(x, r, z_bottom)]
        mesh.uservert = verts
        geom = spec.worldbody.add_geom()
        geom.name = f"segment{i}_{k}"
        geom.type = mujoco.mjtGeom.mjGEOM_MESH
        geom.meshname = mesh.name
        geom.material = "ground"
        geom.contype, geom.conaffinity = 1, 2
        geom.solref = list(CONTACT_SOLREF)


def add_leg(
    spec: mujoco.MjSpec,
    robot: RobotParams,
    parent: mujoco.MjsBody | None = None,
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0),
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
) -> None:
    """The leg: a base box that slides in x and z in the world, or (``parent`` given) is rigid
    on ``parent`` at ``pos``, turned by ``quat``; thigh, shank, foot, touch sensor and the two
    motors."""
    l1, l2 = robot.links.thigh, robot.links.shank
    lm = robot.link_masses
    base = (spec.worldbody if parent is None else parent).add_body()
    base.name = "base"
    base.pos = list(pos)
    base.quat = list(quat)
    if parent is None:
        for name, axis in (("slide_x", [1, 0, 0]), ("slide_z", [0, 0, 1])):
            j = base.add_joint()
            j.name = name
            j.type = mujoco.mjtJoint.mjJNT_SLIDE
            j.axis = axis
    box = base.add_geom()
    box.name = "base"
    box.type = mujoco.mjtGeom.mjGEOM_BOX
    box.size = list(robot.base_size)
    box.mass = robot.mass - lm.total
    box.rgba = [0.2, 0.3, 0.6, 1.0]
    box.contype, box.conaffinity = 0, 0  # body contact is a failure, found geometrically
    cam = base.add_camera()
    cam.name = "side"
    cam.mode = mujoco.mjtCamLight.mjCAMLIGHT_TRACK
    cam.pos = [0.0, -1.6, -0.05]
    cam.quat = [math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0]  # looks along +y, z up

    limits = robot.joint_limits_deg
    parent = base
    for name, length, mass, rng in (
        ("thigh", l1, lm.thigh, limits.hip),
        ("shank", l2, lm.shank, limits.knee),
    ):
        body = parent.add_body()
        body.name = name
        if name == "shank":
            body.pos = [0.0, 0.0, -l1]
        joint = body.add_joint()
        joint.name = "hip" if name == "thigh" else "knee"
        joint.type = mujoco.mjtJoint.mjJNT_HINGE
        joint.axis = [0, -1, 0]
        joint.range = [math.radians(rng[0]), math.radians(rng[1])]
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.armature = robot.armature
        joint.damping = [robot.joint_damping, 0.0, 0.0]  # linear term only
        link = body.add_geom()
        link.name = name
        link.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        link.fromto = [0, 0, 0, 0, 0, -length]
        link.size = [0.008, 0, 0]
        link.mass = mass
        link.rgba = [0.8, 0.8, 0.85, 1.0]
        link.contype, link.conaffinity = 0, 0
        parent = body
    foot = parent.add_geom()
    foot.name = "foot"
    foot.type = mujoco.mjtGeom.mjGEOM_SPHERE
    foot.pos = [0.0, 0.0, -l2]
    foot.size = [robot.foot_radius, 0, 0]
    foot.mass = lm.foot
    foot.friction = [robot.friction, 0.005, 0.0001]
    foot.rgba = [0.1, 0.1, 0.1, 1.0]
    foot.contype, foot.conaffinity = 2, 1
    foot.solref = list(CONTACT_SOLREF)
    site = parent.add_site()
    site.name = "foot"
    site.pos = [0.0, 0.0, -l2]
    site.size = [robot.foot_radius * 1.05, 0, 0]
    touch = spec.add_sensor()
    touch.name = "foot_touch"
    touch.type = mujoco.mjtSensor.mjSENS_TOUCH
    touch.objtype = mujoco.mjtObj.mjOBJ_SITE
    touch.objname = "foot"
    for joint, limit in (("hip", robot.torque_limit.hip), ("knee", robot.torque_limit.knee)):
        act = spec.add_actuator()
        act.name = joint
        act.target = joint
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.ctrlrange = [-limit, limit]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE


def standing_qpos(robot: RobotParams, terrain: Terrain, height: float) -> np.ndarray:
    """qpos [x, z, hip, knee] with the foot centre on the start point, CoM ``height`` above."""
    z0 = terrain.start_height
    q = inverse_kinematics(robot, np.array([0.0, -height]))
    return np.array([terrain.start, z0 + height, q[0], q[1]])


class MujocoIO(IOBackend):
    """IO backend on a MuJoCo model: ``sense()``, ``actuate(tau)``, ``advance()``.

    The per-tick methods use plain floats and preallocated arrays only.
    """

    def __init__(self, robot: RobotParams, terrain: Terrain, timestep: float) -> None:
        self.robot = robot
        self.terrain = terrain
        self.model = build_spec(robot, terrain, timestep).compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.ids = ModelIds(
            touch=m.sensor("foot_touch").adr[0],
            foot_geom=m.geom("foot").id,
        )
        self.timestep = timestep
        self._tau_max = (robot.torque_limit.hip, robot.torque_limit.knee)
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._ctrl = self.data.ctrl
        self._sensordata = self.data.sensordata
        self._touch = int(self.ids.touch)
        self.advance = functools.partial(mujoco.mj_step, self.model, self.data)

    def set_torque_limit(self, hip: float, knee: float) -> None:
        """Make the motors' torque limits ``hip`` and ``knee`` (N m): the clamp of
        :meth:`actuate` and the model's ctrlrange (domain randomization draws them per
        episode: :mod:`leg_env.domain_randomization`)."""
        self._tau_max = (hip, knee)
        self.model.actuator_ctrlrange[:] = [[-hip, hip], [-knee, knee]]

    def reset(self, qpos: np.ndarray) -> Sensors:
        """Put the robot at ``qpos`` [x, z, hip, knee] at rest; time restarts at 0."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos
        mujoco.mj_forward(self.model, self.data)
        return self.sense()

    def sense(self) -> Sensors:
        x, z, q1, q2 = self._qpos.tolist()
        vx, vz, dq1, dq2 = self._qvel.tolist()
        # tuple.__new__ skips the NamedTuple's Python-level __new__ (this runs every tick)
        return _new_sensors(
            Sensors,
            (
                q1,
                q2,
                dq1,
                dq2,
                x,
                z,
                vx,
                vz,
                self._sensordata.item(self._touch) > 0.0,
                self.data.time,
            ),
        )

    def actuate(self, tau_hip: float, tau_knee: float) -> tuple[float, float]:
        """Command joint torques (N m); returns the torques applied after the limit clamp."""
        lim_h, lim_k = self._tau_max
        th = lim_h if tau_hip > lim_h else (-lim_h if tau_hip < -lim_h else tau_hip)
        tk = lim_k if tau_knee > lim_k else (-lim_k if tau_knee < -lim_k else tau_knee)
        ctrl = self._ctrl
        ctrl[0] = th
        ctrl[1] = tk
        return th, tk

    def advance(self) -> None:
        """One control tick: one ``mj_step`` (rebound in ``__init__`` to skip a Python frame)."""
        mujoco.mj_step(self.model, self.data)

    def ground_force(self) -> float:
        """Normal force (N) of the ground on the foot now: the foot's touch sensor (MuJoCo
        sums the normal forces of its contacts); cheap, read every contact tick."""
        return self._sensordata.item(self._touch)

    def contact_force(self) -> tuple[float, float]:
        """Force (N) of the ground on the foot, world x and z, summed over contacts.

        Used for recording only (allocates).
        """
        fx = fz = 0.0
        wrench = np.zeros(6)
        foot = self.ids.foot_geom
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            if foot not in (c.geom1, c.geom2):
                continue
            mujoco.mj_contactForce(self.model, self.data, i, wrench)
            f_world = c.frame.reshape(3, 3).T @ wrench[:3]
            sign = 1.0 if c.geom2 == foot else -1.0  # contact force acts on geom2 → on foot
            fx += sign * f_world[0]
            fz += sign * f_world[2]
        return fx, fz
