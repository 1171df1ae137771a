//! Every run parameter, declared once. Each entry gives the [`RunConfig`] field with its documentation
//! (which is also the flag's help), its default (the paper's value), how it enters the run's fingerprint,
//! and its check. From this list come the struct, its `Default`, `PARAMS` (the flags of `rgoal run`,
//! the keys of a sweep config, the CSV columns, in this order), validation and the fingerprint. Adding a
//! parameter is adding an entry here and reading the field where it acts.
//!
//! A check sees the whole config, so it may compare the parameter with the others.

use super::param::{Fingerprint, Group, Presence, run_params};
use crate::agent::{BetaSchedule, Method, OptionPolicy, Policy, Start, Target, ValueTerm};

/// The largest stack depth limit S accepted. The paper's "unlimited" is S = 100.
pub const MAX_DEPTH: u32 = 100_000;
/// The most thought episodes before each real episode. The paper's largest T is 100.
pub const MAX_THINK: u32 = 100_000;
/// The most model updates per real step of `method = dyna`.
pub const MAX_PLANNING: u32 = 10_000;
/// The most score windows of one run (steps / bin): 8 bytes each while it runs.
pub const MAX_WINDOWS: u64 = 10_000_000;

run_params! {
    /// Real steps in the run.
    steps: u64 = 3_000_000,
        fingerprint: Fingerprint::Skip,
        group: Group::Length,
        check: |c| at_least_one(c.steps);
    /// W, the window of real steps over which the score is counted.
    bin: u64 = 10_000,
        fingerprint: Fingerprint::Skip,
        group: Group::Length,
        check: |c| {
            if c.bin == 0 || c.bin > c.steps {
                return Err(format!("the window must be between 1 and steps ({}), got {}", c.steps, c.bin));
            }
            let windows = c.steps.div_ceil(c.bin);
            if windows > MAX_WINDOWS {
                return Err(format!(
                    "steps / bin = {windows} score windows, more than the limit of {MAX_WINDOWS}; use a larger bin"
                ));
            }
            Ok(())
        };
    /// S, the stack depth limit (0 = flat Sarsa; the paper's "unlimited" is 100).
    depth: u32 = 100,
        fingerprint: Fingerprint::Core,
        group: Group::Rgoal,
        check: |c| {
            if c.depth > MAX_DEPTH {
                return Err(format!("must be at most {MAX_DEPTH}, got {}", c.depth));
            }
            Ok(())
        };
    /// T, thought episodes before each real episode of the main phase.
    think: u32 = 0,
        fingerprint: Fingerprint::Core,
        group: Group::Rgoal,
        check: |c| {
            if c.think > MAX_THINK {
                return Err(format!("must be at most {MAX_THINK}, got {}", c.think));
            }
            Ok(())
        };
    /// P, pre-training length in thousands of real steps.
    pretrain: u64 = 0,
        fingerprint: Fingerprint::Core,
        group: Group::Rgoal,
        check: |c| {
            let Some(steps) = c.pretrain.checked_mul(1000) else {
                return Err(format!(
                    "{} thousand steps is too many: P is at most {} (P x 1000 real steps must fit in 64 bits)",
                    c.pretrain,
                    u64::MAX / 1000
                ));
            };
            // A run that pre-trains to its end has no main phase: no score of the question asked.
            if c.pretrain > 0 && steps >= c.steps {
                return Err(format!(
                    "{} real steps of pre-training (P = {} x 1000) leave no main phase in a run of {} steps: give \
                     more steps than that (or, in a sweep, main_steps: the main phase's length after any P)",
                    steps, c.pretrain, c.steps
                ));
            }
            Ok(())
        };
    /// Learning rate alpha, in (0, 1].
    alpha: f32 = 0.1,
        fingerprint: Fingerprint::Core,
        group: Group::Learning,
        check: |c| {
            if !(c.alpha > 0.0 && c.alpha <= 1.0) {
                return Err(format!("must be in (0, 1], got {}", c.alpha));
            }
            Ok(())
        };
    /// Softmax inverse temperature beta, >= 0.
    beta: f32 = 1.0,
        fingerprint: Fingerprint::Core,
        group: Group::Learning,
        check: |c| finite_at_least_zero(c.beta);
    /// Rc, the reward of a subroutine call, <= 0.
    call_cost: f32 = -1.0,
        fingerprint: Fingerprint::Core,
        group: Group::Learning,
        check: |c| {
            if !(c.call_cost.is_finite() && c.call_cost <= 0.0) {
                return Err(format!(
                    "must be a finite number <= 0 (a call is a cost, not a reward), got {}",
                    c.call_cost
                ));
            }
            Ok(())
        };
    /// The initial Q value where s != g (the paper's -50).
    init_value: f32 = -50.0,
        fingerprint: Fingerprint::Core,
        group: Group::Learning,
        check: |c| {
            if !c.init_value.is_finite() {
                return Err(format!("must be finite, got {}", c.init_value));
            }
            Ok(())
        };
    /// The width of the uniform noise subtracted from the initial Q values (the authors' 0.01).
    init_noise: f32 = 0.01,
        fingerprint: Fingerprint::Core,
        group: Group::Learning,
        check: |c| finite_at_least_zero(c.init_noise);
    /// Pre-training draws landmark pairs within this Euclidean distance (the paper's 8).
    near_distance: f64 = 8.0,
        fingerprint: Fingerprint::Core,
        group: Group::Episodes,
        check: |c| {
            if !(c.near_distance.is_finite() && c.near_distance > 0.0) {
                return Err(format!("must be a finite number > 0, got {}", c.near_distance));
            }
            Ok(())
        };
    /// Step cap per episode (the authors' 100,000).
    max_episode_steps: u64 = 100_000,
        fingerprint: Fingerprint::Core,
        group: Group::Episodes,
        check: |c| at_least_one(c.max_episode_steps);
    /// Virtual-transition (calls, returns, teleports) cap per episode.
    max_episode_virtual: u64 = 1_000_000,
        fingerprint: Fingerprint::Core,
        group: Group::Episodes,
        check: |c| at_least_one(c.max_episode_virtual);
    /// Keep a stack of subgoals (the paper's RGoal); false is the stackless RGoal of its Sec. 2.1.
    stack: bool = true,
        fingerprint: Fingerprint::Variant(|_| true),
        group: Group::Variants,
        check: |_| Ok(());
    /// The policy: softmax or epsilon-greedy.
    policy: Policy = Policy::Softmax,
        fingerprint: Fingerprint::Variant(|_| true),
        group: Group::Variants,
        check: |_| Ok(());
    /// The exploration rate of the epsilon-greedy policy, in [0, 1].
    epsilon: f32 = 0.1,
        fingerprint: Fingerprint::Variant(|c| c.policy == Policy::EpsilonGreedy),
        group: Group::Variants,
        check: |c| {
            if !(0.0..=1.0).contains(&c.epsilon) {
                return Err(format!("must be in [0, 1], got {}", c.epsilon));
            }
            Ok(())
        };
    /// The update's target: sarsa; q-learning (the authors': the largest Q of the next row, every
    /// stored entry); or q-learning-available (the largest Q over the actions available there).
    target: Target = Target::Sarsa,
        fingerprint: Fingerprint::Variant(|_| true),
        group: Group::Variants,
        check: |_| Ok(());
    /// The V term: the row's expectation under the policy, or its max.
    value: ValueTerm = ValueTerm::Expectation,
        fingerprint: Fingerprint::Variant(|_| true),
        group: Group::Variants,
        check: |_| Ok(());
    /// Where main-phase episodes start: on a landmark, or anywhere on the floor.
    start: Start = Start::Landmark,
        fingerprint: Fingerprint::Variant(|_| true),
        group: Group::Episodes,
        check: |_| Ok(());
    /// How beta changes over the run: constant, linear or geometric from beta to beta_end.
    beta_schedule: BetaSchedule = BetaSchedule::Constant,
        fingerprint: Fingerprint::Variant(|_| true),
        group: Group::Variants,
        check: |c| {
            if c.beta_schedule == BetaSchedule::Geometric && !(c.beta > 0.0 && c.beta_end > 0.0) {
                return Err(format!(
                    "a geometric schedule needs beta > 0 and beta_end > 0, got beta = {} and beta_end = {}",
                    c.beta, c.beta_end
                ));
            }
            Ok(())
        };
    /// Beta at the end of the run under a linear or geometric schedule.
    beta_end: f32 = 1.0,
        fingerprint: Fingerprint::Variant(|c| c.beta_schedule != BetaSchedule::Constant),
        group: Group::Variants,
        check: |c| finite_at_least_zero(c.beta_end);
    /// The method: rgoal (the paper's), or a baseline: all-goals, dyna, options or maxq.
    method: Method = Method::Rgoal,
        // Hashed only for a baseline, so that every RGoal run, variants too, keeps its random stream.
        fingerprint: Fingerprint::Variant(|c| c.method != Method::Rgoal),
        group: Group::Baselines,
        presence: Presence::WhenUsed,
        check: method_fits;
    /// Model updates per real step of method dyna (n of Dyna-Q; 0 plans nothing).
    planning: u32 = 0,
        fingerprint: Fingerprint::Variant(|c| c.method == Method::Dyna),
        group: Group::Baselines,
        presence: Presence::WhenUsed,
        check: |c| {
            if c.planning > MAX_PLANNING {
                return Err(format!("must be at most {MAX_PLANNING}, got {}", c.planning));
            }
            if c.planning > 0 && c.method != Method::Dyna {
                return Err(format!(
                    "planning = {} is the model updates of method dyna; method {} does not plan (remove \
                     planning, or set method = dyna)",
                    c.planning, c.method
                ));
            }
            Ok(())
        };
    /// How the options of method options move: learned (the table's row to the landmark) or oracle
    /// (a shortest path, labelled as such).
    options: OptionPolicy = OptionPolicy::Learned,
        fingerprint: Fingerprint::Variant(|c| c.method == Method::Options),
        group: Group::Baselines,
        presence: Presence::WhenUsed,
        check: |c| {
            if c.options != OptionPolicy::Learned && c.method != Method::Options {
                return Err(format!(
                    "options = {} describes the options of method options; method {} has none (remove \
                     options, or set method = options)",
                    c.options, c.method
                ));
            }
            Ok(())
        };
}

/// What a baseline method accepts of the parameters that were made for RGoal: its own depth, no
/// thought-mode, the stack, and a call cost only where it has calls. Each refusal names the
/// parameter and what to set.
fn method_fits(c: &RunConfig) -> Result<(), String> {
    let Some(depth) = c.method.fixed_depth() else {
        return Ok(());
    };
    let m = c.method;
    if c.depth != depth {
        let shape = if depth == 0 {
            "learns flat, without calls"
        } else {
            "has one level of subtasks"
        };
        return Err(format!(
            "method {m} {shape}: set depth = {depth} (got depth = {}), so that the depth column says what \
             the method is",
            c.depth
        ));
    }
    if c.think > 0 {
        return Err(format!(
            "think = {} is RGoal's thought-mode; method {m} has none (set think = 0; method dyna's \
             planning is the planning baseline)",
            c.think
        ));
    }
    if !c.stack {
        return Err(format!(
            "stack = false is the stackless RGoal; method {m} has no stack (set stack = true)"
        ));
    }
    if m == Method::Maxq && (c.target != Target::Sarsa || c.value != ValueTerm::Expectation) {
        return Err(format!(
            "target = {} and value = {} do not act for method maxq: MAXQ-Q's completions always learn \
             toward the max, as Dietterich's do (leave target and value at sarsa and expectation)",
            c.target, c.value
        ));
    }
    if depth == 0 && c.call_cost != -1.0 {
        return Err(format!(
            "call_cost = {} is the cost of a call; method {m} makes none (leave call_cost at -1)",
            c.call_cost
        ));
    }
    Ok(())
}

fn at_least_one(n: u64) -> Result<(), String> {
    if n == 0 {
        return Err("must be at least 1".into());
    }
    Ok(())
}

fn finite_at_least_zero(x: f32) -> Result<(), String> {
    if !(x.is_finite() && x >= 0.0) {
        return Err(format!("must be a finite number >= 0, got {x}"));
    }
    Ok(())
}
