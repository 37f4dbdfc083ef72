# leg.yaml on a slipperier ground: friction 0.6.
# Model error for `--sim-robot leg-friction-06`: the simulator builds this robot, the controller
# and the planner keep leg.yaml. Everything else as in leg.yaml.
mass: 0.91            # kg, all of it (paper, III-A); the planner lumps it at the base
links: {thigh: 0.2, shank: 0.2}        # m, hip-knee and knee-foot centre (docs/design.md)
torque_limit: {hip: 10.0, knee: 10.0}  # N m peak per joint (a quasi-direct-drive leg of this size)
knee: backward        # IK branch: knee behind (-x of) the foot-hip line, i.e. q_knee > 0
friction: 0.6         # foot-ground Coulomb coefficient (docs/design.md)
workspace: {r_min: 0.12, r_max: 0.36, theta_offset_deg: 30, knee_clearance: 0.04}
  # r_min, r_max, theta_offset_deg: the paper's (3c), (3d). knee_clearance (m), ours: added to the
  # thigh length in (3b) so a touchdown leaves the knee room to give (at 0 it lands 1 cm up)
stance_time: 0.15     # s, fixed stance duration (paper, III-B)
boom_radius: 1.25     # m (paper, III-A)
# Simulation-only numbers (not in the paper): light carbon links and a small foot so the legs
# stay under 10 % of the mass, as the paper's point-mass model assumes (II-A).
link_masses: {thigh: 0.03, shank: 0.02, foot: 0.005}   # kg; 0.055 kg = 6 % of the mass
foot_radius: 0.012    # m, rubber foot sphere
base_size: [0.05, 0.04, 0.025]         # m half-extents of the base box (x, y, z)
joint_limits_deg: {hip: [-150, 150], knee: [3, 175]}  # deg; knee stops short of straight
armature: 2.0e-4      # kg m^2 reflected rotor inertia (small-ratio QDD, ~6:1 gearing)
joint_damping: 0.01   # N m s/rad, bearing and drive friction
# What the rig tolerates at a landing (estimates from the leg's own numbers, not measured on a
# rig; docs/agents.md "Landing limits"). The env reports each exceedance and, with the env's
# enforce_landing_limits, fails the jump as hard_landing.
landing_limits:
  peak_force: 80.0      # N, most normal ground force in any contact: the 10 N m knee holds at
                        # most 64 N vertical at the 0.25 m stand pose (76 N at 0.30 m); a larger
                        # force back-drives it towards its stop, so the gearbox and the boom's
                        # bearings take the rest. 80 N (9 body weights) is that plus a 25 % short
                        # overload of a quasi-direct drive
  touchdown_speed: 2.0  # m/s, most CoM speed at touchdown: the settle's damping (stand_kd_z
                        # 33 N s/m) asks 33 * 2 + m g = 75 N to brake a 2 m/s descent, the most
                        # the knee holds in the stance range; faster, the torque limit clamps and
                        # the CoM falls through to r_min
