"""The MuJoCo model of the rig for the emulator: the leg of :mod:`leg_env.sim` rigid at the end
of a boom with yaw and pitch hinges, the terrain laid along the boom's arc.

"Rigid" is a stiff hinge about the boom's tangent at its end (``boom_physics.mount_stiffness``,
the tube's bending), unless that is null: a perfectly rigid chain leaves a planted foot no elastic
give across the leg's plane, so any radial motion the mechanism imposes on it is a slide, and
Coulomb friction spends itself there (docs/hardware.md, "The rigid mount's give").

The leg, the terrain prisms and the options are :mod:`leg_env.sim`'s own builders
(:func:`leg_env.sim.new_spec`, :func:`leg_env.sim.add_terrain` with an
:class:`leg_env.sim.Arc`, :func:`leg_env.sim.add_leg` on the boom); this module adds the boom.
Without the boom (``boom=False``) the model is :func:`leg_env.sim.build_spec`'s, the planar
model ``MujocoIO`` runs, so the emulator reproduces it exactly.
"""

from __future__ import annotations

import math

import mujoco

from leg_env.hardware.boom import planar_to_boom
from leg_env.hardware.config import RigConfig
from leg_env.robot import RobotParams
from leg_env.sim import CONTACT_SOLREF, Arc, add_leg, add_terrain, build_spec, new_spec
from leg_env.terrain import Terrain

ARC_HALF_WIDTH = 0.5
"""m either side of the boom radius the terrain spans: the base circles at R·cos(pitch) (0.86 m
on paper-2's platform with the pitch axis at the ground) and the foot strays ±0.15 m with the
tilt."""
ARC_PIECE = 0.05
"""m of arc per sloped terrain piece, and per side of a flat piece's arcs (a chord's sag at
1.75 m radius: 0.2 mm)."""
ARC_FLAT_PIECE = 1.0
"""m of arc per flat terrain piece at most (a 46 deg sector at the boom radius)."""
TUBE_RADIUS = 0.01
"""m, drawing size of the boom tube (its mass is the config's, spread along the tube)."""
assert CONTACT_SOLREF  # the leg and the terrain keep sim's contact settings


def build_rig_spec(
    robot: RobotParams, rig: RigConfig, terrain: Terrain, timestep: float
) -> mujoco.MjSpec:
    """MjSpec of the leg on the boom over ``terrain`` laid along the arc."""
    b, bp = rig.boom, rig.boom_physics
    spec = new_spec(robot, terrain, timestep)
    spec.modelname = f"legjump-rig-{terrain.name}"
    add_terrain(
        spec, terrain, robot.foot_radius, Arc(b.radius, ARC_HALF_WIDTH, ARC_PIECE, ARC_FLAT_PIECE)
    )
    hub = spec.worldbody.add_body()
    hub.name = "boom_hub"
    hub.pos = [0.0, 0.0, b.pivot_height]
    boom = hub.add_body()
    boom.name = "boom"
    for body, name, axis, stops, damping, friction in (
        (hub, "boom_yaw", [0, 0, 1], b.yaw_stops_deg, bp.yaw_damping, bp.yaw_friction),
        # about -x: a positive pitch lifts the end at (0, -R, 0)
        (boom, "boom_pitch", [-1, 0, 0], b.pitch_stops_deg, bp.pitch_damping, bp.pitch_friction),
    ):
        j = body.add_joint()
        j.name = name
        j.type = mujoco.mjtJoint.mjJNT_HINGE
        j.axis = axis
        j.range = [math.radians(stops[0]), math.radians(stops[1])]
        j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        j.damping = [damping, 0.0, 0.0]
        j.frictionloss = friction
    for body, name, kind, size, pos, mass in (
        (hub, "hub", mujoco.mjtGeom.mjGEOM_SPHERE, 0.03, [0, 0, 0], b.hub_mass),
        (
            boom,
            "counterweight",
            mujoco.mjtGeom.mjGEOM_SPHERE,
            0.04,
            [0, b.counterweight_arm, 0],
            b.counterweight_mass,
        ),
    ):
        g = body.add_geom()
        g.name, g.type, g.size, g.pos = name, kind, [size, 0, 0], pos
        g.mass = max(mass, 1e-6)
        g.contype, g.conaffinity = 0, 0
        g.rgba = [0.3, 0.3, 0.3, 1.0]
    tube = boom.add_geom()
    tube.name = "boom_tube"
    tube.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    tube.fromto = [0, 0, 0, 0, -b.radius, 0]
    tube.size = [TUBE_RADIUS, 0, 0]
    tube.mass = max(b.tube_mass, 1e-6)
    tube.contype, tube.conaffinity = 0, 0
    tube.rgba = [0.1, 0.1, 0.1, 1.0]
    # the leg turned by the mount angle α about the pitch axis' direction (+x: against the
    # pitch), so that its plane is vertical when the boom's pitch is α
    half = b.mount_angle / 2
    mount = (math.cos(half), math.sin(half), 0.0, 0.0)
    if b.mount == "roll" or bp.mount_stiffness is not None:  # a hinge about the tangent
        hinge = boom.add_body()
        hinge.pos = [0.0, -b.radius, 0.0]
        j = hinge.add_joint()
        j.type = mujoco.mjtJoint.mjJNT_HINGE
        j.axis = [-1, 0, 0]
        if b.mount == "roll":  # passive, read by a fifth encoder
            hinge.name, j.name = "roll_mount", "boom_roll"
            j.damping = [bp.roll_damping, 0.0, 0.0]
        else:  # the rigid mount's give: the tube's bending at its end, not measured
            hinge.name, j.name = "mount_flex", "mount_flex"
            j.stiffness = [bp.mount_stiffness, 0.0, 0.0]
            j.damping = [bp.mount_damping, 0.0, 0.0]
        add_leg(spec, robot, parent=hinge, quat=mount)
    else:
        add_leg(spec, robot, parent=boom, pos=(0.0, -b.radius, 0.0), quat=mount)
    return spec


class RigPhysics:
    """The emulator's physics: place the leg, step with torques, read the true state.

    ``state()`` gives the two base encoders (boom yaw and pitch in rad, or x and z in m for the
    planar model), the joints, their velocities, the drives' torques and the foot's touch force.
    """

    def __init__(
        self, robot: RobotParams, rig: RigConfig, terrain: Terrain, timestep: float, boom: bool
    ) -> None:
        self.robot, self.rig, self.terrain, self.boom = robot, rig, terrain, boom
        spec = (
            build_rig_spec(robot, rig, terrain, timestep)
            if boom
            else build_spec(robot, terrain, timestep)
        )
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        names = ("boom_yaw", "boom_pitch") if boom else ("slide_x", "slide_z")
        joints = [m.joint(n) for n in (*names, "hip", "knee")]
        self._qadr = [int(j.qposadr[0]) for j in joints]
        self._vadr = [int(j.dofadr[0]) for j in joints]
        self._touch = int(m.sensor("foot_touch").adr[0])
        roll = boom and rig.boom.mount == "roll"
        self._roll = int(m.joint("boom_roll").qposadr[0]) if roll else None
        self._roll_dof = int(m.joint("boom_roll").dofadr[0]) if roll else None

    def place(self, x: float, z: float, q_hip: float, q_knee: float) -> None:
        """The leg at rest at the planar pose (x, z, hip, knee); physics time 0."""
        mujoco.mj_resetData(self.model, self.data)
        if self.boom:
            b = self.rig.boom
            tilt = b.mount == "rigid"
            a, c = planar_to_boom(self.robot, b.geometry, x, z, q_hip, q_knee, tilt)
        else:
            a, c = x, z
        for adr, v in zip(self._qadr, (a, c, q_hip, q_knee)):
            self.data.qpos[adr] = v
        if self._roll is not None:
            # the leg's plane vertical: pitch + roll - α = 0
            self.data.qpos[self._roll] = self.rig.boom.mount_angle - c
        mujoco.mj_forward(self.model, self.data)

    def step(self, tau_hip: float, tau_knee: float) -> None:
        self.data.ctrl[0] = tau_hip
        self.data.ctrl[1] = tau_knee
        mujoco.mj_step(self.model, self.data)

    def state(self) -> tuple[list[float], list[float], tuple[float, float], float]:
        """(positions [base0, base1, hip, knee, roll], velocities, drive torques, touch force
        N); roll is the roll mount's hinge, 0 without one."""
        d = self.data
        q = [d.qpos[a] for a in self._qadr]
        v = [d.qvel[a] for a in self._vadr]
        if self._roll is not None:
            q.append(d.qpos[self._roll])
            v.append(d.qvel[self._roll_dof])
        else:
            q.append(0.0)
            v.append(0.0)
        tau = (float(d.actuator_force[0]), float(d.actuator_force[1]))
        return q, v, tau, float(d.sensordata[self._touch])
