# The paper's program: miqcp.yaml with only the paper's constraint groups (none of legjump's
# additions), for comparisons with the paper's formulation: legjump plan --config paper-only.
extends: miqcp
groups: [dynamics, flight, footholds, friction, cells, torque]
edge_margin: 0.03  # m; miqcp's wider margin covers legjump's closed-loop landing error
