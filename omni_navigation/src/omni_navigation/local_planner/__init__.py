"""What base_local_planner shares between the local planners: the trajectory generator, the
critics (cost functions) and the scoring of a batch."""
