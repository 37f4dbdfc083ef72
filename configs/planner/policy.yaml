# PlannerPolicy (planners.policy; dataclass planners.policy_config.PolicyConfig): margins that keep a
# plan away from the edges where a small tracking error turns success into failure.
goal_margin: 0.1           # m, the planner aims this far inside the part of the goal open to a
                           # last foothold (at most a quarter of its width)
foot_target_margin: 0.02   # m, the planned foot target stays this far inside the action box
                           # (room for the leg-mass compensation of the target)
compensation_iterations: 3 # fixed-point steps of the leg-mass foot-target compensation
start_into_workspace: 0.02 # m, a touchdown CoM at most this far outside Ω is moved onto Ω before
                           # replanning (the planner starts only inside Ω); farther where the
                           # plan's next jump was made for a state farther off (docs/planner.md)
recovery_hop_speed: 0.3   # m/s, where no plan is found the robot hops in place, its CoM braked to
                           # this speed straight up (a 5 mm hop): the next touchdown near rest
rescue_knee_clearance: 0.0 # m: before that hop, a touchdown without a plan is planned once more
                           # with Ω's knee disc this much wider than the thigh instead of
                           # the robot's knee_clearance (0: the knee may come down to about 1 cm
                           # over the ground, the leg's own limit); null: straight to the hop
effective_mass: null       # kg the planner lumps at the base; null: as below
backend_effective_mass: true  # with effective_mass null: the backend's effective mass where it
                           # has one (RigIO on the boom: the leg plus the boom's I/R²), else the
                           # robot's
backend_foot_slide: 0.009  # m a planted foot may have to slide radially on a backend that says
                           # how far its touchdowns may reach for that (RigIO on the rigid boom
                           # mount: 0.148 m, d²/(2R cos α) = 9 mm; without it a foot planted far
                           # off the base slides, as on paper-2's 37 deg stone); null: no limit
backend_flight: true       # plan each flight with the backend's flight model where it has one
                           # (RigIO on a boom: x = R*yaw runs ahead of the ballistic flight as
                           # the boom pitches up: docs/hardware.md, "The boom's flight")
horizon_jumps: 2           # on a course whose goal lies beyond the planner's max_jumps of the
                           # start (by the course graph, planners/course.py), each decision plans
                           # at most this many jumps toward the best intermediate landing and
                           # executes the first (beyond this many but within max_jumps too, where
                           # the first jump progresses: docs/planner.md); null: always plan to
                           # the goal
horizon_candidates: 4      # intermediate landings tried per decision, best first
horizon_cell: 0.1          # m, width of the course graph's landing cells
horizon_reach:             # the course graph's bounds of one jump (m), coarse: the planner decides
  forward: 1.0             #   the next cell starts at most this far past the current one's end
  up: 0.6                  #   and lies at most this much higher
  down: 0.6                #   or this much lower
