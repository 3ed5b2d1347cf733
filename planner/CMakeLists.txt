# planner library: IK, collision checking (FCL), motion planning (OMPL), execution.
