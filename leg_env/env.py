"""``LegJump-v3``: a boom-mounted leg jumping across piecewise-affine terrain, one jump a step.

The class docstring of :class:`LegJumpEnv` is the manual.
"""

from __future__ import annotations

import math
import os
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np

from leg_env.action import ACTION_SIZE, ActionBounds, JumpAction, load_action_bounds
from leg_env.backend import BackendStop, EffectiveMass, IOBackend, Sensors, lumped_mass
from leg_env.control import MIN_STANCE_TICKS, Failure, JumpController, JumpResult, Trajectory
from leg_env.domain_randomization import EpisodeRandomizer, child_rng
from leg_env.env_config import EnvConfig, load_env_config
from leg_env.robot import RobotParams, load_robot
from leg_env.sim import MujocoIO, standing_qpos
from leg_env.terrain import Terrain, generate_terrain, load_terrain

TerrainSpec = Terrain | str | os.PathLike | None


def resolve_terrain(spec: TerrainSpec) -> Terrain | None:
    """A :class:`Terrain`, a bundled name or a YAML path → Terrain; None stays None (random)."""
    if spec is None or isinstance(spec, Terrain):
        return spec
    return load_terrain(spec)


class LegJumpEnv(gym.Env):
    """A single leg on a boom jumps towards a goal region; one ``step`` is one whole jump.

    An episode starts with the robot standing at rest on ``terrain.start``. Each step runs a
    stance of ``stance_time`` with the action's GRF profile as feedforward torques (plus bounded
    feedback on the CoM, :meth:`leg_env.control.JumpController.stance_reference`), a ballistic
    flight with the swing foot held at ``foot_target``, and ends at the next touchdown or at a
    failure. A touchdown in the goal region is followed by ``settle_time`` of standing control;
    the episode succeeds if the robot stays up.

    **Action** (``Box(10)``, physical units, bounds from ``configs/env/action.yaml``; wrap with
    :func:`leg_env.wrappers.normalize_action` for [-1, 1]):

    =====  ==============  ====  ===========================================================
    index  name            unit  meaning
    =====  ==============  ====  ===========================================================
    0–3    grf_x[1:5]      N     free Bézier coefficients of the horizontal GRF
    4–7    grf_z[1:5]      N     free Bézier coefficients of the vertical GRF (0 = m·g, 5 = 0)
    8–9    foot_target     m     foot (x, z) relative to the base during flight
    =====  ==============  ====  ===========================================================

    **Observation** (``Box(5 + 5·K + 4)``, float32, K = ``n_obs_segments``), positions relative
    to the current foothold (m):

    ========  ===========================================================================
    index     meaning
    ========  ===========================================================================
    0–1       base position x, z relative to the foothold (m)
    2–3       base velocity x, z (m/s)
    4         slope of the current segment (rad)
    5+5k…     segment k from the current one on: x0, z0, x1, z1 (m), 1 if present else 0
    −4…−2     goal region: lower x, upper x, ground z, relative to the foothold (m)
    −1        fraction of the jump budget left (of :attr:`max_jumps`)
    ========  ===========================================================================

    The observation sees the next K segments and the goal wherever it lies. K = 4 (the
    default, which the committed agents were trained with) covers a short course and, on a
    long course of 0.3–0.7 m platforms between gaps, about the next two jumps; a learner for
    long courses sets ``n_obs_segments`` to see as far ahead as it should plan (the planner
    policy's receding horizon plans two jumps, at most the segments up to its target).

    **Reward** = sum of named terms, each in ``info["reward_<name>"]``: ``progress`` (weight ×
    decrease of the foothold's x-distance to the goal region, m), ``success`` (once, after the
    settle), ``failure`` (once, on a failure), ``torque_saturation`` (weight × fraction of
    stance ticks whose torque was clamped).

    **Episode end**: terminated on success or failure (``info["failure"]`` names it: one of
    :class:`leg_env.control.Failure`; a backend that stops the robot, e.g. the rig's watchdog,
    gives ``link_lost``, ``rig_fault``, ``joint_limit`` or ``boom_limit``); truncated after
    :attr:`max_jumps` jumps: the config's ``max_jumps``, or where it is None, from the course:
    at least ``min_jumps`` and ``ceil(jumps_per_metre ·`` the distance from the start to the
    goal's far end ``)``.

    **info** keys: ``is_success``, ``failure``, ``foothold`` [x, z], ``segment`` (index or
    None), ``com`` and ``com_vel`` (base at touchdown), ``flight_time`` (s),
    ``max_torque_ratio``, ``clamped_fraction``, ``jump`` (1-based), the reward terms, the
    landing against the robot's ``landing_limits`` (``touchdown_speed`` m/s, ``touchdown_time``
    s since reset, ``stance_peak_force`` and ``settle_peak_force`` N, ``landing_violations``:
    the limits exceeded; with ``enforce_landing_limits`` one fails the jump as
    ``hard_landing``), and with
    ``record_trajectory=True`` a :class:`leg_env.control.Trajectory` under ``trajectory``.
    No wall-clock values (the same seed gives the same info) from ``MujocoIO``; a backend with
    ``step_info()`` adds its keys (the rig: ``link_*`` statistics).

    **Domain randomization** (the config's ``domain_randomization``, default None): each reset
    draws the simulated robot's mass, link-mass, friction and torque-limit scales and a bias of
    the observation, reported in the reset's ``info["domain_randomization"]``, and every
    observation gets the bias and fresh noise (:mod:`leg_env.domain_randomization`); the
    controller keeps ``robot``.

    Args:
        terrain: None for a random terrain per reset (seeded), a bundled name, a YAML path, or
            a :class:`Terrain`.
        robot: robot YAML path or name (default ``configs/robot/leg.yaml``) or RobotParams.
        config: env YAML path (default ``configs/env/legjump.yaml``) or an EnvConfig.
        render_mode: ``"rgb_array"`` (headless, ``MUJOCO_GL=egl``) or ``"human"``.
        record_trajectory: put the per-tick trajectory of each jump in ``info``.
        io: the IO backend (:class:`leg_env.backend.IOBackend`); None builds a
            :class:`leg_env.sim.MujocoIO` per terrain. A given backend is told each new terrain
            through its ``set_terrain`` (if it has one), must have the config's ``timestep``,
            and is closed by :meth:`close`. Rendering a backend without a MuJoCo model shows
            its readings on a display model.
        sim_robot: the robot the simulator builds (YAML path or name, or RobotParams), where
            it differs from ``robot``, which the controller and a planner policy believe in:
            model error (``configs/robot/*-*.yaml`` variants). None: ``robot``.
        **overrides: any :class:`EnvConfig` field (``difficulty``, ``max_jumps``,
            ``timestep``, ``settle_time``, ``reward={...}``, ``controller={...}``,
            ``render_width``, ...).

    **Version History** (the id's ``vN``: :data:`leg_env.ENV_ID`; an agent directory records
    the version it was trained on, and loading one of another version warns, naming both)

    * v3: the swing retracts the leg at a glancing touchdown (``touchdown_retraction``,
      :func:`leg_env.swing.retraction_sweep`): the foot meets the ground inside the friction
      cone instead of sliding at the base's speed. Every rollout whose touchdown was glancing
      changes. Fixed within v3, no version of its own: a flight whose held foot peaks on a
      surface between two ticks of the touchdown prediction (within ½ g dt², 0.12 mm, above
      it), or meets it within the tick of its apex, lands at its apex; either had been
      predicted never to touch down, the swing timed for ``max_flight_time`` (the planner's
      apex landings on a step or an up-slope ride that edge; no other rollout changes).
    * v2: the stance torques add the leg's own inertia (``stance_inverse_dynamics``,
      :mod:`leg_env.leg_dynamics`): the links' and rotors' share of τ = Jᵀ F, so the ground
      pushes with the commanded GRF and a take-off reaches the velocity the action's GRF implies
      (without it, 2 % short in the vertical on long courses). A fast take-off over an edge
      lifts the trailing foot only as far back as the workspace's ``r_max`` (out of reach,
      the leg straightened and swung forward low). Every rollout changes; the rig's
      ``LegJumpHardware-v0`` runs the same controller.
    * v1: the jump budget follows the course: with ``max_jumps: null`` (the default) it is at
      least ``min_jumps`` and ``jumps_per_metre`` per m, so on a course longer than
      ``min_jumps / jumps_per_metre`` the truncation and the observation's last component (the
      budget fraction left) differ from v0's fixed ``max_jumps``. ``info`` reports each landing
      against the robot's ``landing_limits`` (``enforce_landing_limits``, off by default,
      fails a hard one as ``hard_landing``). A jump runs as in v0's last revision.
    * v0: the env the committed agents in ``models/`` were trained on. The swing's landing
      prediction changed within v0, after ``models/bc`` and ``models/dagger`` were trained:
      the held foot rides on the ballistic whole-robot CoM, a path that peaks within
      ``landing_reach`` under a surface lands there at its apex, a touchdown must come down,
      and a foot within ``corner_skim`` of a corner where the ground turns down skims over it.
      v0 is no longer registered, as its controller is not kept: ``gym.make("LegJump-v0")``
      raises Gymnasium's ``DeprecatedEnv``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 30}
    effective_mass: EffectiveMass = "backend"
    """The mass the controller's stance reference lumps at the base, the one setting the planner
    policy plans with too (:data:`leg_env.backend.EffectiveMass`; a
    :class:`planners.policy.PlannerPolicy` sets it from its ``effective_mass``)."""

    def __init__(
        self,
        terrain: TerrainSpec = None,
        robot: RobotParams | str | os.PathLike | None = None,
        config: EnvConfig | str | os.PathLike | None = None,
        render_mode: str | None = None,
        record_trajectory: bool = False,
        io: IOBackend | None = None,
        sim_robot: RobotParams | str | os.PathLike | None = None,
        **overrides: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: expected one of {self.metadata['render_modes']} or None, "
                f"found {render_mode!r}"
            )
        self.robot = robot if isinstance(robot, RobotParams) else load_robot(robot)
        if sim_robot is not None and io is not None:
            raise ValueError(
                "sim_robot: only for the built-in simulator, but an io backend is given"
            )
        self.sim_robot = (
            self.robot
            if sim_robot is None
            else sim_robot
            if isinstance(sim_robot, RobotParams)
            else load_robot(sim_robot)
        )
        if isinstance(config, EnvConfig):
            self.config = load_env_config(None, **overrides) if overrides else config
        else:
            self.config = load_env_config(config, **overrides)
        randomization = self.config.domain_randomization
        if randomization is not None:
            if io is not None:
                raise ValueError(
                    "domain_randomization: only for the built-in simulator, but an io backend "
                    "is given"
                )
            randomization.check_robot(self.sim_robot)
        self._randomizer = (
            None
            if randomization is None
            else EpisodeRandomizer(randomization, self.config.n_obs_segments)
        )
        ticks = self.robot.stance_time / self.config.timestep
        if round(ticks) < MIN_STANCE_TICKS:
            raise ValueError(
                f"stance_time: {self.robot.stance_time} s is {ticks:.3g} ticks of timestep "
                f"{self.config.timestep} s; a stance needs at least {MIN_STANCE_TICKS}"
            )
        self.bounds: ActionBounds = load_action_bounds()
        self.fixed_terrain = resolve_terrain(terrain)
        self.render_mode = render_mode
        self.record_trajectory = record_trajectory
        self.action_space = gym.spaces.Box(
            self.bounds.low.astype(np.float32),
            self.bounds.high.astype(np.float32),
            (ACTION_SIZE,),
            np.float32,
        )
        k = self.config.n_obs_segments
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (5 + 5 * k + 4,), np.float32)
        if io is not None and abs(io.timestep - self.config.timestep) > 1e-12:
            raise ValueError(
                f"io: the backend's timestep {io.timestep} s differs from the config's "
                f"{self.config.timestep} s"
            )
        self._backend: IOBackend | None = io
        self.terrain: Terrain | None = None
        self.io: IOBackend | None = None
        self._display: MujocoIO | None = None
        self.controller: JumpController | None = None
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None
        self._done = True

    # -- Gymnasium API ----------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = sorted(set(options) - {"terrain"})
        if unknown:
            raise ValueError(f"reset options: unknown key(s) {unknown}; valid: ['terrain']")
        terrain = resolve_terrain(options.get("terrain")) or self.fixed_terrain
        if terrain is None:
            terrain = generate_terrain(self.np_random, self.config.difficulty)
        self._load_terrain(terrain)
        cfg = self.config
        draw = None
        if self._randomizer is not None:
            if seed is not None or self._randomizer.rng is None:  # a child of the env's seed
                self._randomizer.rng = child_rng(self.np_random)
            draw = self._randomizer.new_episode(self.io)
        self.io.reset(standing_qpos(self.robot, terrain, cfg.stand_height))
        self.foothold = (terrain.start, terrain.start_height)
        failure, sensors, _, _ = self.controller.stand(
            self.io, self.foothold, cfg.stand_height, cfg.reset_settle_time
        )
        if failure is not None:  # the terrain's start is no place to stand: bad input
            raise ValueError(
                f"the robot cannot stand at the start of terrain {terrain.name!r} "
                f"({failure.value}); check the start point and stand_height"
            )
        self.sensors = sensors
        self.segment = terrain.segment_at(terrain.start)
        self.jumps = 0
        self._done = False
        info = {"terrain": terrain.name, "foothold": list(self.foothold), "segment": self.segment}
        if draw is not None:
            info["domain_randomization"] = draw.info()
        return self._observe(), info

    def step(self, action: np.ndarray):
        if self._done:
            raise RuntimeError("step() called on a finished episode: call reset() first")
        jump = JumpAction.from_array(action, self.bounds)
        try:
            mass = lumped_mass(self.effective_mass, self.io, self.robot.mass)
            result = self.controller.jump(
                self.io, jump, self.foothold, self.record_trajectory, mass
            )
        except BackendStop as stop:
            result = self._stopped(stop)
        self.jumps += 1
        d_before = self._goal_distance(self.foothold[0])
        failure = result.failure
        success = False
        settle_force = None
        trajectories = [result.trajectory] if result.trajectory is not None else []
        if failure is None:
            self.foothold = result.foothold
            self.segment = self.terrain.segment_at(result.foothold[0])
            if self.terrain.in_goal(result.foothold[0]):
                try:
                    failure, _, settle, settle_force = self.controller.stand(
                        self.io,
                        self.foothold,
                        self.config.stand_height,
                        self.config.settle_time,
                        self.record_trajectory,
                    )
                except BackendStop as stop:
                    failure, settle = Failure(stop.failure), None
                if settle is not None:
                    trajectories.append(settle)
                success = failure is None
        landing = self._landing(result, settle_force)
        if landing["landing_violations"] and self.config.enforce_landing_limits:
            if failure is None:
                failure = Failure.HARD_LANDING
            success = False
        self.sensors = self.io.sense()
        reward, reward_info = self._get_rew(d_before, result, failure, success)
        terminated = success or failure is not None
        truncated = not terminated and self.jumps >= self.max_jumps
        self._done = terminated or truncated
        info = self._get_info(result, failure, success, reward_info, trajectories)
        info.update(landing)
        if self.render_mode == "human":
            self.render()
        return self._observe(), reward, terminated, truncated, info

    def _landing(self, result: JumpResult, settle_force: float | None) -> dict[str, Any]:
        """The ``info`` keys of this step's landing against the robot's ``landing_limits``:
        the touchdown speed (m/s, None without a touchdown), the peak normal ground forces (N)
        of the stance and of the settle (None where not run or not measured: the rig), and
        the names of the limits they exceed."""
        limits = self.robot.landing_limits
        s = result.sensors
        speed = None
        if result.failure is None and result.takeoff is not None:
            speed = float(np.hypot(s.vx, s.vz))
        violations = []
        if speed is not None and speed > limits.touchdown_speed:
            violations.append("touchdown_speed")
        forces = [f for f in (result.peak_force, settle_force) if f is not None]
        if forces and max(forces) > limits.peak_force:
            violations.append("peak_force")
        return {
            "touchdown_speed": speed,
            "touchdown_time": float(s.time),
            "stance_peak_force": result.peak_force,
            "settle_peak_force": settle_force,
            "landing_violations": violations,
        }

    def _stopped(self, stop: BackendStop) -> JumpResult:
        """The result of a jump the backend stopped (the robot is already stopped)."""
        s = self.io.sense()
        return JumpResult(
            failure=Failure(stop.failure),
            sensors=s,
            foothold=self.foothold,
            takeoff=None,
            flight_time=0.0,
            max_torque_ratio=0.0,
            clamped_fraction=0.0,
            trajectory=None,
        )

    def __reduce_ex__(self, protocol):
        """Refuse ``copy.copy``, ``copy.deepcopy`` and pickling: the MuJoCo data, the jump
        controller and its swing predictor share state that a copy does not carry over
        consistently, so a copy with the same qpos, qvel and time would still diverge from the
        original on the same action."""
        raise TypeError(
            f"{type(self).__name__} cannot be copied or pickled (its MuJoCo data, jump "
            f"controller and swing predictor would not follow); build a new env and reset it "
            f"with the same seed and terrain instead"
        )

    def render(self):
        if self.io is None:
            raise RuntimeError("render() before reset()")
        if self.render_mode == "rgb_array":
            return self.render_frame()
        if self.render_mode == "human":
            if self._viewer is None:
                if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
                    raise RuntimeError(
                        "render_mode='human' needs a display; use render_mode='rgb_array' "
                        "(MUJOCO_GL=egl) on a headless machine"
                    )
                import mujoco.viewer

                io = self._render_io()
                self._viewer = mujoco.viewer.launch_passive(io.model, io.data)
            self._render_io()
            self._viewer.sync()
        return None

    def close(self) -> None:
        """Close the renderer and viewer, and the backend if it was given (the rig's sends
        torque-off)."""
        self._close_render()
        if self._backend is not None:
            self._backend.close()

    def _close_render(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # -- hooks -----------------------------------------------------------------------------

    def _load_terrain(self, terrain: Terrain) -> None:
        if self.io is not None and terrain == self.terrain:
            return
        self.terrain = terrain
        if self._backend is None:
            self.io = MujocoIO(self.sim_robot, terrain, self.config.timestep)
        else:
            self._backend.set_terrain(terrain)
            self.io = self._backend
        self._display = None
        self.controller = JumpController(
            self.robot, terrain, self.config.controller, self.config.timestep
        )
        self._close_render()  # renderer and viewer belong to the old model

    def _goal_distance(self, x: float) -> float:
        lo, hi = self.terrain.goal
        return max(lo - x, 0.0, x - hi)

    def _get_rew(
        self, d_before: float, result: JumpResult, failure: Failure | None, success: bool
    ) -> tuple[float, dict[str, float]]:
        w = self.config.reward
        progress = d_before - self._goal_distance(self.foothold[0]) if failure is None else 0.0
        terms = {
            "progress": w.progress * progress,
            "success": w.success if success else 0.0,
            "failure": w.failure if failure is not None else 0.0,
            "torque_saturation": w.torque_saturation * result.clamped_fraction,
        }
        return float(sum(terms.values())), terms

    def _get_info(self, result, failure, success, reward_info, trajectories) -> dict[str, Any]:
        s = result.sensors
        info: dict[str, Any] = {
            "is_success": bool(success),
            "failure": None if failure is None else failure.value,
            "foothold": [float(result.foothold[0]), float(result.foothold[1])],
            "segment": self.terrain.segment_at(result.foothold[0]),
            "com": [s.x, s.z],
            "com_vel": [s.vx, s.vz],
            "flight_time": float(result.flight_time),
            "max_torque_ratio": float(result.max_torque_ratio),
            "clamped_fraction": float(result.clamped_fraction),
            "jump": self.jumps,
        }
        info.update({f"reward_{k}": v for k, v in reward_info.items()})
        info.update(self.io.step_info())
        if trajectories:
            info["trajectory"] = Trajectory.concatenate(trajectories)
        return info

    @property
    def max_jumps(self) -> int:
        """The jump budget of an episode on the current terrain: the config's ``max_jumps``;
        where that is None, at least ``min_jumps`` and ``jumps_per_metre`` per m (rounded up)
        from the start to the goal's far end, so the budget follows the course's length."""
        cfg = self.config
        if cfg.max_jumps is not None:
            return cfg.max_jumps
        if self.terrain is None:
            return cfg.min_jumps
        length = max(0.0, self.terrain.goal[1] - self.terrain.start)
        return max(cfg.min_jumps, math.ceil(cfg.jumps_per_metre * length - 1e-9))

    def _current_segment_index(self) -> int:
        """Segment of the foothold, or (after a failure over a gap) the next one ahead."""
        x = self.foothold[0]
        i = self.terrain.segment_at(x)
        if i is not None:
            return i
        for j, seg in enumerate(self.terrain.segments):
            if seg.x0 > x:
                return j
        return len(self.terrain.segments) - 1

    def _observe(self) -> np.ndarray:
        """The observation the agent gets: :meth:`_get_obs`, with the episode's sensing errors
        under domain randomization."""
        obs = self._get_obs()
        return obs if self._randomizer is None else self._randomizer.observe(obs)

    def _get_obs(self) -> np.ndarray:
        s: Sensors = self.sensors
        fx, fz = self.foothold
        segs = self.terrain.segments
        i0 = self._current_segment_index()
        obs = [s.x - fx, s.z - fz, s.vx, s.vz, segs[i0].angle]
        for k in range(self.config.n_obs_segments):
            if i0 + k < len(segs):
                g = segs[i0 + k]
                obs += [g.x0 - fx, g.z0 - fz, g.x1 - fx, g.z1 - fz, 1.0]
            else:
                obs += [0.0, 0.0, 0.0, 0.0, 0.0]
        lo, hi = self.terrain.goal
        goal_z = self.terrain.height_at(lo)
        obs += [lo - fx, hi - fx, goal_z - fz, 1.0 - self.jumps / self.max_jumps]
        return np.array(obs, dtype=np.float32)

    # -- rendering -------------------------------------------------------------------------

    def _render_io(self) -> MujocoIO:
        """The backend if it is a MuJoCo one, else a display model posed at its reading."""
        if isinstance(self.io, MujocoIO):
            return self.io
        if self._display is None:
            self._display = MujocoIO(self.sim_robot, self.terrain, self.config.timestep)
        s = self.io.sense()
        self._display.data.qpos[:] = [s.x, s.z, s.q_hip, s.q_knee]
        mujoco.mj_forward(self._display.model, self._display.data)
        return self._display

    def _get_renderer(self) -> mujoco.Renderer:
        if self._renderer is None:
            self._renderer = mujoco.Renderer(
                self._render_io().model, self.config.render_height, self.config.render_width
            )
        return self._renderer

    def render_frame(self, qpos: np.ndarray | None = None) -> np.ndarray:
        """RGB frame (H, W, 3) of the current state, or of ``qpos`` [x, z, hip, knee]."""
        renderer = self._get_renderer()
        io = self._render_io()
        data = io.data
        if qpos is not None:
            data = mujoco.MjData(io.model)
            data.qpos[:] = qpos
            mujoco.mj_forward(io.model, data)
        renderer.update_scene(data, camera="side")
        return renderer.render().copy()

    def render_trajectory(self, trajectory: Trajectory, fps: int = 30) -> list[np.ndarray]:
        """Frames at ``fps`` (simulated time) of a recorded trajectory, for a video."""
        if len(trajectory.t) == 0:
            return []
        times = np.arange(trajectory.t[0], trajectory.t[-1], 1.0 / fps)
        idx = np.searchsorted(trajectory.t, times)
        model = self._render_io().model
        data = mujoco.MjData(model)
        renderer = self._get_renderer()
        frames = []
        for i in idx:
            data.qpos[:] = [*trajectory.base[i], *trajectory.q[i]]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera="side")
            frames.append(renderer.render().copy())
        return frames
