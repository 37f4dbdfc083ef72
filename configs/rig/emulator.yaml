# The emulator's physics and noise (leg_env.hardware.emulator), beyond the rig's description in
# rig.yaml. Each key's meaning, unit and range: docs/settings.md.
boom_physics:
  yaw_damping: 0.02         # N m s/rad
  pitch_damping: 0.02       # N m s/rad
  yaw_friction: 0.02        # N m
  pitch_friction: 0.02      # N m
  roll_damping: 0.01        # N m s/rad
  mount_stiffness: 600.0    # N m/rad: EI/R of the 0.25 kg tube (25 x 1.6 mm carbon, E 75 GPa)
  mount_damping: 0.5        # N m s/rad: damping ratio ~0.25 with the leg's 0.0018 kg m^2 (91 Hz)
sensors:
  joint_encoder_bits: 14    # bits
  boom_encoder_bits: 17     # bits
  velocity_noise: 0.05      # rad/s
  boom_velocity_noise: 0.002  # rad/s
  torque_noise: 0.05        # N m
  contact_threshold: 0.5    # N
motor:
  bandwidth_hz: 300.0       # Hz
