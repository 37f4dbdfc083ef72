"""The MIQCP planner as a policy for ``LegJump-v3``, with SB3's ``predict`` convention.

It is an *expert*: it reads the env's terrain and the robot's touchdown state directly (the
observation is ignored), plans with :class:`planners.miqcp.MiqcpPlanner`, and returns the
plan's next :class:`leg_env.action.JumpAction` as the flat action. Two modes:

* ``open_loop`` — plan the whole sequence at the episode start (fewest jumps), then play it;
* ``replan`` — re-solve from every actual touchdown state with the number of jumps the last
  plan had left, on the already built problem (only its Parameters change); where that has no
  solution it tries one jump more (up to the planner's ``max_jumps``: a landing short of the
  plan may need it) unless no take-off from that touchdown is feasible at all
  (:meth:`planners.miqcp.MiqcpPlanner.takes_off`); where nothing is found it plans with the
  *rescue planner* (Ω's knee disc at ``rescue_knee_clearance``, the leg's own limit, rather
  than the robot's margin) and plays that plan's first jump, and where that has none either
  it plays on the last plan. (No fewest-jumps search from one jump: the first stance from that
  touchdown is the same for every count, so where one count fails for want of it, all do.)

On a course whose goal lies beyond the planner's ``max_jumps`` jumps of the start (by the
course graph of :mod:`planners.course`: fewest-jumps mode would not reach it), ``replan``
recedes instead: every decision plans at most
``horizon_jumps`` jumps, to the goal once it is within reach and otherwise to the best
intermediate landing by the graph's terminal cost (jumps to the goal through it), on the part
of the terrain from the current segment to that landing's, and executes only the first jump
(:mod:`planners.receding`). Where the goal lies beyond ``horizon_jumps`` but within
``max_jumps``, the episode recedes too when the receding decision's first jump lands nearer
the goal by the graph; otherwise the fewest-jumps search plans the whole course.

The planner's point mass is the whole robot, so the policy hands it the whole-robot CoM
(:func:`leg_env.robot.com_offset`), not the base, and converts the planned landing back into a
foot target relative to the *base* (leg-mass compensation): without it, the ~6 % of the mass
in the leg shifts each landing by a centimetre or more. It also aims ``goal_margin`` inside the
goal and keeps ``foot_target_margin`` inside the action box (``configs/planner/policy.yaml``).

``planner="nlp"`` plans with the paper's NLP instead (:class:`planners.nlp.NlpPlanner`, from
the initial guess ``nlp_init``) behind the same seam (:meth:`PlannerPolicy.planner`): the
margins, the start moved into Ω and the leg-mass compensation are the same; a failed replan
always tries one jump more (a local method proves no absence of a take-off).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from leg_env.action import JumpAction
from leg_env.backend import EffectiveMass, lumped_mass
from leg_env.env import LegJumpEnv
from leg_env.ground import Ground
from leg_env.robot import RobotParams, com_state
from leg_env.swing import predict_touchdown
from leg_env.terrain import Terrain
from planners.course import CourseGraph, Target
from planners.foot_target import compensated_foot_target, planning_bounds
from planners.miqcp import MiqcpPlanner, PlannerConfig, load_planner_config
from planners.miqcp.flight_model import FlightModel
from planners.miqcp.groups.footholds import goal_footholds
from planners.plan import Plan, PlanJump, TouchdownState, ballistic_arc
from planners.policy_config import PolicyConfig, load_policy_config
from planners.policy_start import moved_onto_workspace, outruns_knee_clearance, start_allowance
from planners.receding import RecedingHorizon
from planners.recovery import recovery_action

MODES = ("replan", "open_loop")
PLANNERS = ("miqcp", "nlp")
"""The planners a :class:`PlannerPolicy` can plan with."""


class PlannerPolicy:
    """Expert policy around the MIQCP planner.

    Args:
        env: the env made by ``gym.make("LegJump-v3", ...)`` (wrappers allowed; the planner
            acts in physical units, so give it the env without ``normalize_action``).
        mode: ``replan`` or ``open_loop``.
        effective_mass: the mass (kg) the planner lumps at the base: a number is that mass,
            ``"backend"`` the backend's ``effective_mass`` (on the boom rig the leg's mass plus
            the boom's inertia over its radius squared; the robot's mass on a backend without
            one, e.g. ``MujocoIO``), ``"robot"`` the robot's mass; None takes
            ``configs/planner/policy.yaml`` (``effective_mass``, else ``"backend"`` if
            ``backend_effective_mass``, else ``"robot"``). The choice becomes the env's
            ``effective_mass`` setting, which the controller's stance reference reads too
            (:data:`leg_env.backend.EffectiveMass`); the env keeps the robot's mass for the
            rest (the controller's weight feedforward, the leg-mass compensation).
        config: the planner config: a bundled name (``miqcp``, the default, or
            ``paper-only``), a YAML path, or a :class:`PlannerConfig`.
        policy_config: the margins; default ``configs/planner/policy.yaml``.
        planner: ``miqcp`` (default) or ``nlp`` (the paper's NLP, ballistic flights only).
        nlp_init: the NLP's initial guess, ``zeros``, ``heuristic`` (default) or ``miqcp``.
        **planner_options: overrides of that config (e.g. ``solver="SCIP"``).

    Attributes:
        no_plan: True when no plan was found at the episode start (nothing to play).
        plan: the plan the last action came from.
        initial_plan: the plan made at the episode start.
        planned_foothold: where the plan expects the current jump to land (world, m).
        decision_times_s: wall time (s) of each ``predict`` in this episode.
        plans: every plan of the episode, in order.
        executed: the planned jump behind each action of the episode, in order.
        receding: whether this episode plans with the receding horizon (its goal lies beyond
            the planner's ``max_jumps`` jumps of the start by the course graph, or beyond
            ``horizon_jumps`` with a first jump that progresses).
        targets: the landing each receding decision planned toward, in order.
    """

    def __init__(
        self,
        env: gym.Env,
        mode: str = "replan",
        effective_mass: float | str | None = None,
        config: str | Path | PlannerConfig | None = None,
        policy_config: PolicyConfig | None = None,
        planner: str = "miqcp",
        nlp_init: str = "heuristic",
        **planner_options: Any,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"mode: expected one of {list(MODES)}, found {mode!r}")
        if planner not in PLANNERS:
            raise ValueError(f"planner: expected one of {list(PLANNERS)}, found {planner!r}")
        self.planner_kind, self.nlp_init = planner, nlp_init
        base = env.unwrapped
        if not isinstance(base, LegJumpEnv):
            raise TypeError(f"PlannerPolicy needs a LegJump-v3 env, found {type(base).__name__}")
        self.env: LegJumpEnv = base
        self.mode = mode
        if isinstance(config, PlannerConfig):
            self.config = dataclasses.replace(config, **planner_options)
        else:
            self.config = load_planner_config(config, overrides=planner_options or None)
        self.policy_config = policy_config or load_policy_config()
        if effective_mass is None:
            effective_mass = self.policy_config.effective_mass
            if effective_mass is None:
                backend = self.policy_config.backend_effective_mass
                effective_mass = "backend" if backend else "robot"
        if isinstance(effective_mass, str) and effective_mass not in ("backend", "robot"):
            raise ValueError(
                f"effective_mass: expected a mass in kg, 'backend', 'robot' or None, found "
                f"{effective_mass!r}"
            )
        base.effective_mass = effective_mass  # the env's one setting, the controller's too
        self._planner: Any = None  # a MiqcpPlanner or an NlpPlanner
        self._terrain: Terrain | None = None
        self._horizon: RecedingHorizon | None = None
        self._rescue: RecedingHorizon | None = None
        self._ground: Ground | None = None
        self._reset_episode()

    def _reset_episode(self) -> None:
        self.no_plan = False
        self.plan: Plan | None = None
        self.initial_plan: Plan | None = None
        self.planned_foothold: tuple[float, float] | None = None
        self.decision_times_s: list[float] = []
        self.plans: list[Plan] = []
        self.executed: list[PlanJump] = []
        self.receding = False
        self.targets: list[Target] = []
        self.rescues = 0
        self._step_in_plan = 0

    def planner(self) -> Any:
        """The planner of the env's current terrain (built once per terrain), aiming
        ``goal_margin`` inside the part of the goal open to a foothold (at most a quarter of
        its width; past a step down the planner's ``step_margin`` closes the rest, and a margin
        off the whole goal could leave nothing) and
        ``foot_target_margin`` inside the action box, within the backend's ``foot_reach``
        (see :meth:`foot_reach`), and with the backend's flight (see :meth:`flight_model`)."""
        env = self.env
        if self._planner is None or self._terrain != env.terrain:
            self._planner = self._make_planner(self.aim(env.terrain), self.planner_kind)
            self._terrain = env.terrain
            self._horizon = None
            self._rescue = None
            self._ground = None
        return self._planner

    def aim(self, terrain: Terrain) -> Terrain:
        """``terrain`` with its goal narrowed to the part the planner aims at: ``goal_margin``
        inside the part open to a foothold (at most a quarter of its width)."""
        lo, hi = goal_footholds(terrain, self.config)  # the goal's part open to a foothold
        if hi <= lo:  # none of it is: the whole goal, and the planner says why not
            lo, hi = terrain.goal
        gm = min(self.policy_config.goal_margin, 0.25 * (hi - lo))
        return Terrain(terrain.name, terrain.segments, (lo + gm, hi - gm), terrain.start)

    def _make_planner(self, terrain: Terrain, kind: str, robot: RobotParams | None = None) -> Any:
        """A planner of ``kind`` (``miqcp`` or ``nlp``) of ``terrain`` with the policy's robot
        (or ``robot``), action box, reach and flight: a :class:`MiqcpPlanner`, or an
        :class:`planners.nlp.NlpPlanner` (which plans ballistic flights only, so a backend's
        flight model is refused)."""
        env = self.env
        bounds = planning_bounds(
            env.bounds, self.policy_config.foot_target_margin, self.foot_reach()
        )
        stand = env.config.stand_height
        if kind == "miqcp":
            return MiqcpPlanner(
                robot or self.planning_robot(),
                terrain,
                self.config,
                bounds,
                stand,
                self.flight_model(),
            )
        if self.flight_model() is not None:
            raise ValueError(
                "planner 'nlp' plans ballistic flights only, and the backend has a flight "
                "model: set backend_flight: false in configs/planner/policy.yaml"
            )
        from planners.nlp import NlpPlanner  # CasADi loads only for the NLP

        return NlpPlanner(
            self.planning_robot(), terrain, self.nlp_init, bounds=bounds, stand_height=stand
        )

    def ground(self) -> Ground:
        """Height queries on the env's terrain (built once per terrain)."""
        self.planner()  # drops the ground of an earlier terrain
        if self._ground is None:
            self._ground = Ground(self.env.terrain, 0.0)
        return self._ground

    def horizon(self) -> RecedingHorizon:
        """The receding horizon of the env's terrain (:mod:`planners.receding`, built once per
        terrain): its course graph of the aimed terrain, window planners made like the
        policy's MIQCP planner, and :meth:`lands_as_planned` as its check."""
        self.planner()  # drops the horizon of an earlier terrain
        if self._horizon is None:
            pc, aimed = self.policy_config, self.aim(self.env.terrain)
            graph = CourseGraph.build(aimed, self.config, pc.horizon_reach, pc.horizon_cell)
            self._horizon = self._receding(graph, self.planning_robot())
        return self._horizon

    def _receding(self, graph: CourseGraph, robot: RobotParams) -> RecedingHorizon:
        """A receding horizon on the env's terrain over ``graph`` whose windows are MIQCP
        planners of ``robot``."""
        pc = self.policy_config
        return RecedingHorizon(
            self.env.terrain,
            self.aim(self.env.terrain),
            self.config,
            pc.horizon_jumps,
            pc.horizon_candidates,
            graph,
            robot,
            lambda terrain: self._make_planner(terrain, "miqcp", robot),
            self.lands_as_planned,
        )

    def rescue_horizon(self) -> RecedingHorizon:
        """The receding horizon of the rescue planner (built once per terrain, on first use):
        the policy's, with Ω's knee disc only ``rescue_knee_clearance`` wider than the thigh
        (:func:`leg_env.robot.knee_disc`), so the knee may come down to the ground's edge of
        what the leg can do rather than to the robot's margin above it."""
        graph = self.horizon().graph
        if self._rescue is None:
            robot = self.planning_robot()
            ws = dataclasses.replace(
                robot.workspace, knee_clearance=self.policy_config.rescue_knee_clearance
            )
            self._rescue = self._receding(graph, dataclasses.replace(robot, workspace=ws))
        return self._rescue

    def foot_reach(self) -> float | None:
        """m, how far ahead of or behind the CoM the planner may put a touchdown: the backend's
        ``foot_reach(slide)`` for ``backend_foot_slide`` (on the rigid boom mount a foot planted
        d off the base slides about d²/(2R) radially as the base passes over it), None where the
        backend has none (``MujocoIO``, the roll mount) or the config sets no slide."""
        slide = self.policy_config.backend_foot_slide
        return None if slide is None else self.env.io.foot_reach(slide)

    def flight_model(self) -> FlightModel | None:
        """The backend's ``flight`` where ``backend_flight`` is on: on the boom rig x = R·ψ
        runs ahead of the ballistic flight as the boom pitches up
        (:class:`leg_env.hardware.boom.BoomFlight`), so the planner plans each flight with what
        that adds to the ballistic one; None (ballistic) on a backend without one
        (``MujocoIO``, a planar rig)."""
        if not self.policy_config.backend_flight:
            return None
        return self.env.io.flight

    def planning_robot(self) -> RobotParams:
        """The env's robot with the planner's lumped mass (see ``effective_mass``)."""
        robot = self.env.robot
        mass = lumped_mass(self.effective_mass, self.env.io, robot.mass)
        return robot if mass == robot.mass else dataclasses.replace(robot, mass=mass)

    @property
    def effective_mass(self) -> EffectiveMass:
        """The env's ``effective_mass`` setting, which the planner and the controller's stance
        reference both read (this policy set it from its ``effective_mass`` argument)."""
        return self.env.effective_mass

    def planning_start(self, start: TouchdownState) -> TouchdownState:
        """``start`` with its CoM moved onto Ω where a touchdown left it outside by at most
        :meth:`start_allowance` (m) (:func:`planners.policy_start.moved_onto_workspace`);
        farther out, or inside, ``start`` as it is."""
        slope = self.env.terrain.slope_angle(start.segment)
        return moved_onto_workspace(self.env.robot, slope, start, self.start_allowance(start))

    def start_allowance(self, start: TouchdownState) -> float:
        """m a touchdown's CoM may be moved onto Ω before the planner starts there
        (:func:`planners.policy_start.start_allowance`): ``start_into_workspace``, or more
        where the touchdown ends a jump of the current plan whose next jump would be played
        instead and lies farther off."""
        plan, k = self.plan, self._step_in_plan
        stale = plan.jumps[k] if plan is not None and 0 < k < len(plan.jumps) else None
        allowed = self.policy_config.start_into_workspace
        return start_allowance(allowed, self.env.robot.stance_time, start, stale)

    def touchdown_state(self) -> TouchdownState:
        """The env's state at the current touchdown (whole-robot CoM), as the planner's start."""
        env = self.env
        s = env.sensors
        com, vel = com_state(
            env.robot,
            np.array([s.q_hip, s.q_knee]),
            np.array([s.x, s.z]),
            np.array([s.dq_hip, s.dq_knee]),
            np.array([s.vx, s.vz]),
        )
        segment = env.segment
        if segment is None:
            segment = env.terrain.segment_at(env.foothold[0])
        # the measured foot centre sits within a contact depth of the surface: put it on it
        x = float(env.foothold[0])
        foothold = (x, env.terrain.segments[segment].height_at(x))
        return TouchdownState(
            foothold,
            segment,
            (float(com[0]), float(com[1])),
            (float(vel[0]), float(vel[1])),
        )

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """Next jump action (physical units, float32). ``observation`` is not used."""
        t0 = time.perf_counter()
        if self.env.jumps == 0:
            self._reset_episode()
        action = self._decide()
        self.decision_times_s.append(time.perf_counter() - t0)
        return action, state

    def _decide(self) -> np.ndarray:
        planner = self.planner()
        if self.env.jumps == 0 and self.mode == "replan":
            self.receding = self.horizon().recedes(self.touchdown_state())
            if not self.receding and (action := self._start_receding()) is not None:
                return action
        if self.receding:
            return self._decide_receding()
        fresh = self.plan is None
        if fresh or self.mode == "replan":
            start = self.planning_start(self.touchdown_state())
            left = None if fresh else max(1, len(self.plan.jumps) - self._step_in_plan)
            plan = planner.plan(start, left, explain=fresh)  # a failed replan's "why" goes unread
            retry = not plan.feasible and left is not None and left < planner.config.max_jumps
            if retry and planner.takes_off(start):
                plan = planner.plan(start, left + 1, explain=False)
            astray = plan.feasible and not self.lands_as_planned(plan)
            if astray and self.mode == "replan" and self.horizon().recedes(start, beyond=0):
                # the controller would put the first jump down elsewhere: this decision
                # toward intermediate landings instead, each checked alike
                return self._decide_receding()
            if plan.feasible:
                self.plan, self._step_in_plan = plan, 0
                self.plans.append(plan)
                if fresh:
                    self.initial_plan = plan
            elif self.mode == "replan" and self.horizon().recedes(start, beyond=0):
                # no plan to the goal from here (at the start, or a replan after a landing off
                # the plan): more jumps toward intermediate landings, not the stale plan's jump
                self.receding = True
                return self._decide_receding()
            elif fresh:
                self.no_plan = True
                self.planned_foothold = None
                return self.recovery_action()
            elif (rescued := self._rescued()) is not None:
                return rescued
        if self._step_in_plan >= len(self.plan.jumps):
            # the last plan is played out but the episode goes on: plan anew (fewest jumps)
            plan = planner.plan(self.planning_start(self.touchdown_state()), explain=False)
            if not plan.feasible:
                if (rescued := self._rescued()) is not None:
                    return rescued
                self.planned_foothold = None
                return self.recovery_action()
            self.plan, self._step_in_plan = plan, 0
            self.plans.append(plan)
        return self._play()

    def lands_as_planned(self, plan: Plan) -> bool:
        """Whether the env's controller puts the first jump of ``plan`` down where the plan
        does: the foot held at the jump's target, riding the plan's take-off on a ballistic
        flight (as the controller predicts it), comes down
        (:func:`leg_env.swing.predict_touchdown`, which times the swing) within the planner's
        ``edge_margin`` of the next foothold. A plan that flies the tucked foot over a
        platform on which the held foot's path comes down is one the controller lands on the
        platform instead. Also True where the prediction finds no touchdown (it then says
        nothing about this plan)."""
        jump = plan.jumps[0]
        nxt = plan.jumps[1].foothold if len(plan.jumps) > 1 else plan.final["foothold"]
        cfg = self.env.config.controller
        # held so that the ballistic flight ends at the foothold: where the flight is not
        # ballistic (the boom rig's flight_shift) the controller's prediction is not either
        flown = ballistic_arc((0.0, 0.0), jump.vel_takeoff, [jump.flight_time])[0]
        foot = (nxt[0] - flown[0], nxt[1] - flown[1], *jump.vel_takeoff)
        touchdown = predict_touchdown(self.ground(), cfg, foot)
        if touchdown.time >= cfg.max_flight_time:
            return True
        return abs(touchdown.x - nxt[0]) <= self.config.edge_margin

    def plan_course(self, start: TouchdownState | None = None) -> Plan:
        """A plan from ``start`` (default the env's current state) to the goal in the
        planner's own model. With the receding horizon it chains each decision's first jump,
        the next decision starting from that jump's planned touchdown: one plan of the whole
        course whose every jump meets the true limits (``check_plan`` holds it), with status
        ``feasible`` (not proved optimal) and ``stats.decisions``. Else the fewest-jumps
        plan, and where that has none, the receding chain. At most the env's ``max_jumps``
        decisions. The suites' feasibility check (:mod:`agents.suite_check`) and ``legjump
        plan``'s answer where the one-MILP mode runs out of time."""
        start = self.planning_start(start or self.touchdown_state())
        if not self.horizon().recedes(start):
            plan = self.planner().plan(start, explain=True)  # a failure says why
            if plan.feasible or not self.horizon().recedes(start, beyond=0):
                return plan
        return self.horizon().chain(start, self.env.max_jumps)

    def _decide_receding(self) -> np.ndarray:
        """Plan toward the best target (:meth:`RecedingHorizon.plan`) and play its first jump;
        where no target has a plan, play on the last plan."""
        start = self.planning_start(self.touchdown_state())
        slope = self.env.terrain.slope_angle(start.segment)
        outruns = outruns_knee_clearance(self.env.robot, slope, start)
        if outruns and (rescued := self._rescued()) is not None:
            return rescued  # no plan keeps this start out of the policy's knee disc
        found = self.horizon().plan(start)
        if found is not None:
            return self._play_toward(found[0], found[1])
        if not outruns and (rescued := self._rescued()) is not None:
            return rescued
        if self.plan is None:
            self.no_plan = True
        if self.plan is None or self._step_in_plan >= len(self.plan.jumps):
            self.planned_foothold = None
            return self.recovery_action()
        return self._play()

    def _start_receding(self) -> np.ndarray | None:
        """At the start of a course whose goal the course graph puts beyond ``horizon_jumps``
        but within the planner's ``max_jumps``: the receding horizon's first jump, where its
        plan's first jump lands nearer the goal by the graph, and the episode recedes from
        then on; None otherwise (fewest-jumps mode decides). The receding decision solves
        windows of at most ``horizon_jumps`` jumps, where the fewest-jumps search tries every
        count up to ``max_jumps`` over the whole course (its costliest decision, seconds at 3
        jumps); a first jump without progress (a hop in place before the jump to a landing
        the graph puts one jump away) would be played again from the next touchdown, so that
        start is left to the full search."""
        horizon = self.horizon()
        start = self.planning_start(self.touchdown_state())
        if not horizon.recedes(start, horizon.horizon_jumps):  # False without a horizon
            return None
        found = horizon.plan(start)
        if found is None or not horizon.progresses(start, found[0], found[2]):
            return None
        self.receding = True
        return self._play_toward(found[0], found[1])

    def _rescued(self) -> np.ndarray | None:
        """After a touchdown from which the planner has no plan: the first jump of the rescue
        planner's (:meth:`rescue_horizon`), or None where it has none either, where the rescue
        is off (``rescue_knee_clearance`` null, or no less than the robot's own, which leaves
        nothing new to plan) or before the first jump (a start without a plan is the planner's
        ``no_plan``). The plan's landings go to the robot's own margin again: the next
        touchdown plans with the policy's planner first."""
        knee = self.policy_config.rescue_knee_clearance
        own = self.env.robot.workspace.knee_clearance
        if knee is None or knee >= own or self.env.jumps == 0:
            return None
        found = self.rescue_horizon().plan(self.planning_start(self.touchdown_state()))
        if found is None:
            return None
        self.rescues += 1
        return self._play_toward(found[0], found[1])

    def _play_toward(self, plan: Plan, target: Target) -> np.ndarray:
        """Adopt a receding decision's ``plan`` toward ``target`` and play its first jump."""
        self.plan, self._step_in_plan = plan, 0
        self.plans.append(plan)
        self.targets.append(target)
        if self.initial_plan is None:
            self.initial_plan = plan
        return self._play()

    def _play(self) -> np.ndarray:
        """The action of the current plan's next jump (and where it should land)."""
        k = self._step_in_plan
        jump = self.plan.jumps[k]
        nxt = (
            self.plan.jumps[k + 1].foothold
            if k + 1 < len(self.plan.jumps)
            else self.plan.final["foothold"]
        )
        self.planned_foothold = (float(nxt[0]), float(nxt[1]))
        target = compensated_foot_target(
            self.env.robot,
            np.array(jump.com_landing),
            np.array(nxt),
            self.policy_config.compensation_iterations,
        )
        self._step_in_plan += 1
        self.executed.append(jump)
        action = JumpAction(tuple(jump.grf_x[1:5]), tuple(jump.grf_z[1:5]), tuple(target))
        return action.to_array().astype(np.float32)

    def recovery_action(self) -> np.ndarray:
        """The action where there is no plan to follow: the braking hop in place of
        :func:`planners.recovery.recovery_action`, from the touchdown's CoM velocity to
        ``recovery_hop_speed`` straight up, its horizontal force within the controller's
        ``stand_friction`` share of the cone."""
        env = self.env
        return recovery_action(
            env.robot,
            env.action_space.low,
            env.action_space.high,
            self.touchdown_state().com_vel,
            self.policy_config.recovery_hop_speed,
            env.config.controller.stand_friction,
        )
