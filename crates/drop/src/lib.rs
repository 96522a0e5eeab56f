//! Deterministic Robust Optimistic Planning (the paper's Algorithm 1), with OPD as the one-model
//! case. It will hold the tree arena, the robust u/b values and the planner (issue 3).
