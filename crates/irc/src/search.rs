//! Algorithm 2's loop: evaluate a set of policies, update the set by policy search, return the best.

use crate::{HullPolicy, IntervalSystem, IrcError, SurrogateConfig, surrogate::evaluate_into};

/// What a policy search returns.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchOutcome<P> {
    /// The best policy found (the argmax of the surrogate objective over every evaluated policy).
    pub policy: P,
    /// Its surrogate value v̂(π), a lower bound of its robust return if the predictor is sound.
    pub surrogate: f64,
    /// How many policies were evaluated (for tree search: how many nodes were expanded).
    pub evaluations: usize,
}

/// A policy search over interval predictions: the "update Π by policy search" of Algorithm 2.
pub trait PolicySearch<S: IntervalSystem + ?Sized> {
    /// The policies it returns.
    type Policy;

    /// Searches for the policy maximising the surrogate objective from `initial`.
    ///
    /// # Errors
    /// Configuration errors, and any [`IrcError`] the evaluation reports.
    fn search(
        &mut self,
        system: &S,
        initial: &S::Hull,
    ) -> Result<SearchOutcome<Self::Policy>, IrcError>;
}

/// A policy search written as Algorithm 2 spells it: a set Π of policies, evaluated as a whole,
/// then updated from the values, until resources run out. Run it with [`robust_control`].
pub trait PolicySet<S: IntervalSystem + ?Sized> {
    /// A member of Π (for example a parameter vector).
    type Member: Clone;

    /// The policy a member stands for.
    fn policy<'a>(&'a self, member: &'a Self::Member) -> impl HullPolicy<S> + 'a;

    /// The initial set Π.
    fn initial(&mut self) -> Vec<Self::Member>;

    /// Replaces `members` by the next set, from the current one and its surrogate values (same
    /// order), in place (so the set can reuse the members' storage); `false` when the resources
    /// are exhausted (or the next set would be empty).
    fn update(&mut self, members: &mut Vec<Self::Member>, values: &[f64]) -> bool;
}

/// Algorithm 2 (Interval-based Robust Control): evaluates every policy of the set on the
/// predicted hulls, updates the set by policy search while resources remain, and returns the
/// best policy ever evaluated. Ties keep the earliest evaluated policy.
///
/// # Errors
/// [`IrcError::InvalidSetting`] if the initial set is empty, and any evaluation error.
pub fn robust_control<S, Q>(
    system: &S,
    initial: &S::Hull,
    config: SurrogateConfig,
    set: &mut Q,
) -> Result<SearchOutcome<Q::Member>, IrcError>
where
    S: IntervalSystem + ?Sized,
    Q: PolicySet<S>,
{
    let mut members = set.initial();
    if members.is_empty() {
        return Err(IrcError::InvalidSetting {
            field: "initial policy set",
            value: "0 policies".to_owned(),
            expected: "at least one policy",
        });
    }
    let mut best: Option<(Q::Member, f64)> = None;
    let mut evaluations = 0;
    let mut values = Vec::with_capacity(members.len());
    let mut scratch = Vec::with_capacity(config.horizon().min(crate::PREALLOCATED));
    loop {
        values.clear();
        for member in &members {
            let v = evaluate_into(system, initial, &set.policy(member), config, &mut scratch)?;
            evaluations += 1;
            if best.as_ref().is_none_or(|(_, b)| v > *b) {
                best = Some((member.clone(), v));
            }
            values.push(v);
        }
        if !set.update(&mut members, &values) || members.is_empty() {
            break;
        }
    }
    let (policy, surrogate) =
        best.expect("the initial set is non-empty, so one policy was evaluated");
    Ok(SearchOutcome { policy, surrogate, evaluations })
}
