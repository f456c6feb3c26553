# Source A's model with our free-space compensation: the defaults without the first-return free space
# (model.first_return_free_log_odds 0, the default before it was measured).
model: {first_return_free_log_odds: 0}
