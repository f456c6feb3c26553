# Source A §5.3.1: the carving model (negative evidence in front of every return), no extra compensation,
# and none of our first-return free space (the carving model already carves in front of every return).
model: {mode: carving, first_return_free_log_odds: 0}
integrator: {free_space: none}
