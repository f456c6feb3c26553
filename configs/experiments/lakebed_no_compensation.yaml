# Source A ch. 5/6: no carving and NO free-space compensation (only positive evidence), as A has it:
# without our first-return free space either.
model: {first_return_free_log_odds: 0}
integrator: {free_space: none}
