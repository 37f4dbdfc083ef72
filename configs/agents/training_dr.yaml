# `legjump train --training configs/agents/training_dr.yaml`: training.yaml with domain
# randomization of the training envs (leg_env.domain_randomization; docs/agents.md, "Domain
# randomization and the wide distribution"). The held-out evaluation that picks best_model.zip
# stays nominal.
features: [flat, step_up, step_down, gap, slope_up, slope_down]
terrain_repeats: 4
curriculum:
  start: 0.0
  step: 0.1
  max: 1.0
  threshold: 0.6
  window: 200
eval:
  freq: 5000
  episodes: 30
  difficulty: 0.5
checkpoint_freq: 20000
critic_warmup: 0
domain_randomization:      # each episode's simulated robot: [low, high] scales, drawn uniformly
  mass_scale: [0.9, 1.15]        # total mass, the change on the base (leg-mass-110 is 1.1)
  link_mass_scale: [0.75, 1.6]   # thigh; shank with foot, one draw each (leg-heavy-leg is 1.5)
  friction_scale: [0.7, 1.1]     # foot-ground Coulomb coefficient (leg-friction-06 is 0.75)
  torque_scale: [0.85, 1.05]     # hip and knee limits, one draw each (leg-torque-90 is 0.9)
  observation_noise:       # std of fresh noise at every observation (estimates, not measured):
    base_position: 0.002   # m: the boom's encoders read 0.06 mm, its lean and flex more
    base_velocity: 0.05    # m/s: a touchdown's velocity estimate through the impact
    slope: 0.01            # rad (0.6 deg)
    terrain: 0.005         # m: every visible segment end and the goal's bounds
  observation_bias:        # std of an offset drawn per episode and held (calibration errors):
    base_position: 0.005   # m
    base_velocity: 0.02    # m/s
    slope: 0.02            # rad (1.1 deg): a course's tilt against its map
    terrain: 0.01          # m: a course measured by hand to about a centimetre
