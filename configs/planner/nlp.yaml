# NLP jump planner (planners.nlp; dataclass planners.nlp.config.NlpConfig): the canonical
# nonlinear program the reference paper benchmarks its MIQCP against (Sec. IV-C, Fig. 9),
# solved by IPOPT through CasADi. Method and where it differs from the MIQCP: docs/paper.md.
n_t: 6                    # samples per stance (paper's N_t for this comparison) where Ω and the
                          # true torque |J(q)ᵀF| <= τ_max are imposed, equal phases incl. ends
terrain_smoothing: 0.02   # m, half-width ε of the blend at each segment end: the smooth height
                          # equals the terrain farther than ε from every end (quintic smoothstep)
gap_depth: 0.3            # m, the smooth ground over a gap lies this far below the lowest
                          # segment (the paper's terrain had no gaps; ours do)
edge_width: 0.03          # m, the edge penalty falls from 1 at a segment end (and over gaps) to
                          # 0 this far inside (the foothold constraints' role, Fig. 9(b))
edge_weight: 2.0          # N s, weight of the edge penalty per landing foothold in the cost
heuristic_flight_time: 0.3  # s, flight time of each jump in the heuristic initial guess
max_jumps: 3              # fewest-jumps mode tries 1..max_jumps
miqcp_config: paper-only  # MIQCP config of the comparison and of the `miqcp` warm start; its
                          # flight-time and take-off velocity ranges bound the NLP's too
miqcp_overrides:          # the paper's MIQCP resolution in Sec. IV-C
  n_t: 6                  # samples per stance
  n_r: 3                  # radial cells
  n_theta: 4              # angular cells
ipopt_options:            # IPOPT options (casadi's "ipopt." prefix added)
  max_iter: 3000          # iterations before IPOPT gives up (status time_limit)
  max_cpu_time: 60.0      # s of CPU time before IPOPT gives up (status time_limit)
  tol: 1.0e-8             # IPOPT's convergence tolerance (scaled NLP error)
  constr_viol_tol: 1.0e-9 # largest constraint violation of a converged point
  print_level: 0          # no IPOPT log
  sb: "yes"               # no IPOPT banner
