//! Interval-based Robust Control (the paper's Algorithm 2), generic over systems that predict
//! state intervals under a policy and bound the reward from below over an interval. It will hold
//! the surrogate objective and the policy-search loop (issue 5).
