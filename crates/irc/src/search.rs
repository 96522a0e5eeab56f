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
///
/// A search is robust over a finite set of **initial hulls**: the surrogate of a policy is the
/// minimum over the hulls of its surrogate from each ([`robust_value`]). The hulls stand for
/// the pieces the uncertainty was cut into: the parts of a partition of Θ, or one hull per
/// member of a finite model set (each with its own interval of parameters). If every state
/// reachable under some admissible parameter lies in one of the hulls' predictions, the
/// minimum is a lower bound of the robust return (Property 1 applied to each piece).
pub trait PolicySearch<S: IntervalSystem + ?Sized> {
    /// The policies it returns.
    type Policy;

    /// Searches for the policy maximising the robust surrogate over `initials` (at least one
    /// hull: [`robust_control`] checks it).
    ///
    /// # Errors
    /// Configuration errors, and any [`IrcError`] the evaluation reports.
    fn search_over(
        &mut self,
        system: &S,
        initials: &[S::Hull],
    ) -> Result<SearchOutcome<Self::Policy>, IrcError>;

    /// [`PolicySearch::search_over`] from a single hull.
    ///
    /// # Errors
    /// As [`PolicySearch::search_over`].
    fn search(
        &mut self,
        system: &S,
        initial: &S::Hull,
    ) -> Result<SearchOutcome<Self::Policy>, IrcError> {
        self.search_over(system, std::slice::from_ref(initial))
    }
}

/// The robust surrogate of `policy` over `initials`: the minimum over the hulls of
/// [`evaluate_into`]'s value from each, `f64::INFINITY` for no hull. `scratch` is reused.
///
/// # Errors
/// As [`evaluate_into`].
pub fn robust_value<S, P>(
    system: &S,
    initials: &[S::Hull],
    policy: &P,
    config: SurrogateConfig,
    scratch: &mut Vec<f64>,
) -> Result<f64, IrcError>
where
    S: IntervalSystem + ?Sized,
    P: HullPolicy<S> + ?Sized,
{
    let mut value = f64::INFINITY;
    for hull in initials {
        value = value.min(evaluate_into(system, hull, policy, config, scratch)?);
    }
    Ok(value)
}

/// A policy search written as Algorithm 2 spells it: a set Π of policies, evaluated as a whole,
/// then updated from the values, until resources run out. Wrap it in a [`SetSearch`] to run it
/// with [`robust_control`].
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

/// A [`PolicySet`] run as a [`PolicySearch`]: Algorithm 2's evaluate-and-update loop, with the
/// surrogate's discount and horizon. Ties keep the earliest evaluated policy.
#[derive(Clone, Debug)]
pub struct SetSearch<Q> {
    set: Q,
    config: SurrogateConfig,
}

impl<Q> SetSearch<Q> {
    /// Runs `set` with the surrogate settings `config`.
    pub fn new(set: Q, config: SurrogateConfig) -> Self {
        Self { set, config }
    }

    /// The policy set, after the searches run so far.
    pub fn into_inner(self) -> Q {
        self.set
    }
}

impl<S: IntervalSystem + ?Sized, Q: PolicySet<S>> PolicySearch<S> for SetSearch<Q> {
    type Policy = Q::Member;

    fn search_over(
        &mut self,
        system: &S,
        initials: &[S::Hull],
    ) -> Result<SearchOutcome<Q::Member>, IrcError> {
        run_set(system, initials, self.config, &mut self.set)
    }
}

/// Algorithm 2's loop over a policy set: evaluates every member on `initials`, updates the set
/// while resources remain, returns the best member ever evaluated.
pub(crate) fn run_set<S, Q>(
    system: &S,
    initials: &[S::Hull],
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
            let v = robust_value(system, initials, &set.policy(member), config, &mut scratch)?;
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

/// Algorithm 2 (Interval-based Robust Control): the best policy `search` finds for the
/// uncertain system whose initial states the hulls `initials` enclose (one hull for a single
/// parameter box; several for a partition of it, or for a finite model set combined with
/// interval parameters). The returned surrogate is the minimum over the hulls of the policy's
/// surrogate value, a lower bound of its robust return when the predictor is sound
/// (Property 1).
///
/// The searches: [`OptimisticSearch`](crate::OptimisticSearch) (optimistic planning over
/// action sequences, what the authors ran), [`CrossEntropy`](crate::CrossEntropy), or any
/// [`PolicySet`] through a [`SetSearch`].
///
/// # Errors
/// [`IrcError::NoInitialHulls`] if `initials` is empty, and any error of the search.
pub fn robust_control<S, P>(
    system: &S,
    initials: &[S::Hull],
    search: &mut P,
) -> Result<SearchOutcome<P::Policy>, IrcError>
where
    S: IntervalSystem + ?Sized,
    P: PolicySearch<S> + ?Sized,
{
    if initials.is_empty() {
        return Err(IrcError::NoInitialHulls);
    }
    search.search_over(system, initials)
}
