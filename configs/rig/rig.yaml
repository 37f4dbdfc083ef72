# The boom rig around the leg (paper, III-A) as built: what an operator of a real rig measures
# and fills in. Each key's meaning, unit and range: docs/settings.md. The driver's settings are
# in driver.yaml, the emulator's physics and noise in emulator.yaml. Not in the paper: everything
# but the 1.25 m radius; these are the values of a light carbon boom with a counterweight, chosen
# for the 0.91 kg leg.
boom:
  radius: 1.25              # m
  pivot_height: -0.012      # m: the planted foot's contact point on flat ground, so that the foot
                            # need not slide radially as the boom pitches up
  upright_height: 0.25      # m: the env's stand_height (a 12.1 deg mount)
  tube_mass: 0.25           # kg
  counterweight_mass: 0.4   # kg, set so that the boom's weight at the leg equals its inertia
  counterweight_arm: 0.12   # m   there (0.087 kg both): a point mass at the leg
  hub_mass: 0.3             # kg
  yaw_stops_deg: [-40.0, 110.0]    # deg: terrain x in [-0.87, 2.4] m at the radius
  pitch_stops_deg: [-30.0, 65.0]   # deg
  mount: rigid
firmware:
  rate_hz: 1000             # Hz
  watchdog_ms: 20.0         # ms
  off_after_ms: 200.0       # ms
  command_stale_ms: 5.0     # ms
  session_timeout_ms: 2000.0  # ms
  datagrams_per_tick: 16    # one command per reading plus a few (OFF repeats, PING, BYE); at
                            # about 20 us each at most ~0.3 ms of the 1 ms period
  damping_gain: 0.3         # N m s/rad
