# The boom rig around the leg (paper, III-A): geometry and dynamics of the boom, the sensors and
# motors the emulator models, the firmware's own rules, the controller-side safety limits and
# the link. Dataclass leg_env.hardware.config.RigConfig; docs/hardware.md explains each group.
# Not in the paper: everything but the 1.25 m radius and the four encoders; these are the values
# of a light carbon boom with a counterweight, chosen for the 0.91 kg leg.
boom:
  radius: 1.25              # m, pitch axis to the leg's base; must equal leg.yaml's boom_radius
  pivot_height: -0.012      # m, height of the pitch axis above z = 0: the planted foot's contact
                            # point on flat ground. With the axis at hip height (0.35) a planted
                            # foot lies 0.25-0.36 m below it and must slide radially as the boom
                            # pitches up (benchmarks/results/boom_geometry.md)
  upright_height: 0.25      # m, base height at which the leg's plane is vertical: the leg is
                            # mounted on the boom at the pitch that puts the base there,
                            # asin((upright_height - pivot_height) / radius) (12.1 deg here), so
                            # that it stands upright at the env's stand_height
  tube_mass: 0.25           # kg, carbon tube from the pivot to the leg (a uniform rod)
  counterweight_mass: 0.4   # kg, behind the pivot, set so that the boom's weight at the leg
  counterweight_arm: 0.12   # m   equals its inertia there (0.087 kg both): a point mass at the leg
  hub_mass: 0.3             # kg, yaw hub and bearings (a 3 cm sphere on the axis)
  yaw_damping: 0.02         # N m s/rad, bearing viscous friction
  pitch_damping: 0.02       # N m s/rad
  yaw_friction: 0.02        # N m, bearing Coulomb friction (MuJoCo frictionloss)
  pitch_friction: 0.02      # N m
  yaw_stops_deg: [-40.0, 110.0]    # mechanical stops (terrain x in [-0.87, 2.4] m at the radius)
  pitch_stops_deg: [-30.0, 65.0]   # (paper-2's platform: 47 deg with the pitch axis at z = 0)
  mount: rigid              # the leg on the boom's end: rigid (the paper's: its plane tilts with
                            # the pitch, so a planted foot must slide radially as the leg
                            # extends), or roll (a passive hinge about the tangent keeps the plane
                            # vertical; no encoder). docs/hardware.md, "The boom's cost"
  roll_damping: 0.01        # N m s/rad of that hinge
  mount_stiffness: 600.0    # N m/rad, the rigid mount's give about the tangent at the boom's end:
                            # the tube's bending, EI/R (25 x 1.6 mm carbon, E 75 GPa: the 0.25 kg
                            # tube); 0.24 deg under a 10 N radial push at the foot; rigid mount
                            # only. null: perfectly rigid, where a planted foot has no elastic give
                            # across the leg's plane (docs/hardware.md, "The rigid mount's give")
  mount_damping: 0.5        # N m s/rad of that give (damping ratio ~0.25 with the leg's
                            # 0.0018 kg m^2 about it: a 91 Hz mode)
sensors:
  joint_encoder_bits: 14    # counts per turn of the hip and knee encoders (0.022 deg)
  boom_encoder_bits: 17     # counts per turn of the boom encoders (0.06 mm at the radius)
  velocity_noise: 0.05      # rad/s std of the joint velocity estimates
  boom_velocity_noise: 0.002  # rad/s std of the boom velocity estimates (2.5 mm/s)
  torque_noise: 0.05        # N m std of the measured joint torques (motor current × k_t)
  contact_threshold: 0.5    # N, foot force that closes the contact switch
motor:
  bandwidth_hz: 300.0       # first-order torque response of the drives
  damping_gain: 0.3         # N m s/rad of the DAMPING mode, τ = -k q̇ (the firmware's)
firmware:
  rate_hz: 1000             # sensor packets per second (the control loop)
  watchdog_ms: 20.0         # no valid command this long: DAMPING
  off_after_ms: 200.0       # DAMPING this long without a valid command: OFF
  command_stale_ms: 5.0     # a command answering a reading older than this is dropped
  session_timeout_ms: 2000.0  # no packet from the controller this long: the session ends
  datagrams_per_tick: 16    # the most datagrams taken from the socket per 1 ms period; the rest
                            # wait in the socket (the kernel drops what overflows it). A
                            # controller sends one command per reading plus a few (3 OFF
                            # repeats, a PING, a BYE): 16 leaves it room, and a flood of any rate
                            # cannot starve the loop or delay the watchdog (docs/hardware.md)
link:
  host: 127.0.0.1           # the rig's address when none is given
  port: 9870                # its UDP port
  watchdog_ms: 20.0         # RigIO: no valid reading this long is link_lost
  lockstep_watchdog_ms: 1000.0  # the same against a lockstep emulator (a test's busy process)
  handshake_timeout_ms: 300.0  # per HELLO try
  handshake_tries: 5
  ack_timeout_ms: 500.0     # per TERRAIN / PLACE try (the emulator rebuilds its model)
  ack_tries: 10
  torque_off_repeats: 3     # OFF commands sent on a stop, close() and exit (UDP may drop one)
  idle_after_ms: 3.0        # real-time rig: controller silent this long, RigIO holds the pose
  hold_kp: 20.0             # N m/rad, the hold's joint stiffness (plus the last torque)
  hold_kd: 0.3              # N m s/rad
  hold_max_s: 10.0          # after this long holding: DAMPING
  seq_window: 16            # packets a sequence number may lie ahead of the newest accepted
                            # (beyond: dropped as ahead, the newest kept): a forged packet at the
                            # window's edge holds back at most 15 genuine ones, under the 20
                            # commands of firmware.watchdog_ms at 1 kHz
  seq_window_per_s: 2000.0  # packets/s the window widens by while nothing is accepted, so that a
                            # sender that lost a burst is taken again: twice the 1 kHz a sender
                            # numbers (a reading or a command a tick, and a few replies)
  key_file: null            # file with the shared HMAC-SHA256 key (>= 16 bytes, e.g.
                            # `python -c "import secrets; print(secrets.token_hex(32))"`, mode
                            # 600); null: no tag, loopback only (an address off loopback without
                            # a key is an error). docs/hardware.md, "Threat model"
safety:
  joint_soft_deg: {hip: [-135.0, 135.0], knee: [8.0, 168.0]}   # beyond: DAMPING
  joint_hard_deg: {hip: [-145.0, 145.0], knee: [4.0, 173.0]}   # beyond: OFF and joint_limit
  boom_yaw_deg: [-35.0, 105.0]    # beyond: OFF and boom_limit (inside the stops)
  boom_pitch_deg: [-25.0, 60.0]
