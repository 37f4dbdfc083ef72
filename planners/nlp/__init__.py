"""The canonical NLP of the reference paper's comparison (Sec. IV-C, Fig. 9), solved by IPOPT
through CasADi: the terrain as one smooth function, an edge penalty for the foothold choice,
and the true torque limit through the leg's inverse kinematics. ``docs/paper.md`` sets its
results beside the MIQCP's."""

from planners.nlp.config import NlpConfig, load_nlp_config
from planners.nlp.initial import INITS
from planners.nlp.planner import NlpPlanner, impulse

__all__ = ["INITS", "NlpConfig", "NlpPlanner", "impulse", "load_nlp_config"]
