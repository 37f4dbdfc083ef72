# The driver's link and safety settings (leg_env.hardware.rig_io.RigIO; the emulator binds the
# link's address). Each key's meaning, unit and range: docs/settings.md.
link:
  host: 127.0.0.1
  port: 9870
  watchdog_ms: 20.0         # ms
  lockstep_watchdog_ms: 1000.0  # ms
  handshake_timeout_ms: 300.0   # ms
  handshake_tries: 5
  ack_timeout_ms: 500.0     # ms
  ack_tries: 10
  torque_off_repeats: 3
  idle_after_ms: 3.0        # ms
  hold_kp: 20.0             # N m/rad
  hold_kd: 0.3              # N m s/rad
  hold_max_s: 10.0          # s
  seq_window: 16            # packets: 15 held back at most, under the 20 commands of the
                            # firmware's 20 ms watchdog at 1 kHz
  seq_window_per_s: 2000.0  # packets/s: twice the 1 kHz a sender numbers
  key_file: null
safety:
  joint_soft_deg: {hip: [-135.0, 135.0], knee: [8.0, 168.0]}   # deg
  joint_hard_deg: {hip: [-145.0, 145.0], knee: [4.0, 173.0]}   # deg
  boom_yaw_deg: [-35.0, 105.0]    # deg
  boom_pitch_deg: [-25.0, 60.0]   # deg
