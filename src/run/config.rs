//! What a [`RunConfig`] means beyond its fields: whether it can be used, the agent it makes, the beta of
//! an episode, and the fingerprint that seeds its random stream. Each of these reads the declaration in
//! [`super::params`], so a new parameter needs nothing here.

use super::param::{Fingerprint, RawValue};
use super::params::{PARAMS, RunConfig};
use crate::agent::{AgentParams, BetaSchedule, Policy, QInit, Start, Target, Variant};
use crate::base::ConfigError;
use crate::base::hash::Fnv1a;
use crate::world::Maze;

impl RunConfig {
    /// Checks every value in declaration order, naming the first bad one by its key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for p in PARAMS {
            (p.check)(self).map_err(|m| ConfigError::new(p.name, m))?;
        }
        Ok(())
    }

    /// Checks what depends on the map as well: pre-training needs at least one near pair.
    pub fn validate_for(&self, maze: &Maze) -> Result<(), ConfigError> {
        self.validate()?;
        if self.pretrain > 0 && maze.near_pairs(self.near_distance).is_empty() {
            return Err(ConfigError::new(
                "pretrain",
                format!(
                    "this map has no landmark pair within distance {}; pre-training needs one (set pretrain = 0 \
                     or a larger near_distance)",
                    self.near_distance
                ),
            ));
        }
        Ok(())
    }

    /// The learning parameters of the agent of this run.
    pub fn agent_params(&self) -> AgentParams {
        AgentParams {
            alpha: self.alpha,
            beta: self.beta,
            call_cost: self.call_cost,
            depth: self.depth,
            variant: self.variant(),
        }
    }

    /// What a baseline of this run is built from (see [`RunConfig::method`]).
    pub fn baseline_params(&self) -> crate::baseline::BaselineParams {
        crate::baseline::BaselineParams {
            method: self.method,
            agent: self.agent_params(),
            init: self.q_init(),
            planning: self.planning,
            options: self.options,
        }
    }

    /// Whether a greedy score can be read from this run's table: it follows RGoal's greedy policy, which
    /// the flat methods' tables and the learned options' (an option's row is a subroutine's) give, and
    /// MAXQ's decomposition and the oracle's shortest paths do not. The error says why and what to do.
    pub fn check_greedy(&self) -> Result<(), ConfigError> {
        use crate::agent::{Method, OptionPolicy};
        let why = match (self.method, self.options) {
            (Method::Maxq, _) => {
                "method maxq keeps its values as MAXQ's completions, which RGoal's greedy policy cannot follow"
            }
            (Method::Options, OptionPolicy::Oracle) => "oracle options follow shortest paths that are not in the table",
            _ => return Ok(()),
        };
        Err(ConfigError::new(
            "greedy",
            format!("the greedy score reads RGoal's greedy policy from the table, and {why}: leave greedy out for it"),
        ))
    }

    /// The agent's variant (the paper's RGoal by default).
    pub fn variant(&self) -> Variant {
        Variant {
            stack: self.stack,
            policy: self.policy,
            epsilon: self.epsilon,
            target: self.target,
            value: self.value,
        }
    }

    /// Beta for an episode that starts after `step` real steps.
    pub fn beta_at(&self, step: u64) -> f32 {
        self.beta_schedule.at(self.beta, self.beta_end, step, self.steps)
    }

    /// The beta to set before an episode that starts after `step` real steps, or `None` when beta is
    /// constant (the agent keeps the beta it was built with).
    pub(crate) fn scheduled_beta(&self, step: u64) -> Option<f32> {
        (self.beta_schedule != BetaSchedule::Constant).then(|| self.beta_at(step))
    }

    /// The initial values of the run's Q table: `init_value` and `init_noise`.
    pub fn q_init(&self) -> QInit {
        QInit {
            value: self.init_value,
            noise: self.init_noise,
        }
    }

    /// The fingerprint of everything that shapes a run's trajectory: the map and the learning parameters.
    /// `steps` and `bin` are left out on purpose: they only say how long to run and how to count, so a
    /// longer run continues a shorter one with the same seed exactly, step for step. The variant
    /// parameters enter only when the run is not the paper's agent, so that its runs keep their random
    /// streams (see [`Fingerprint`]).
    pub fn fingerprint(&self, maze: &Maze) -> u64 {
        let mut h = Fnv1a::new();
        h.write(b"rgoal-run-v1");
        h.write_u64(maze.fingerprint());
        for p in PARAMS {
            if let Fingerprint::Core = p.fingerprint {
                (p.hash)(self, &mut h);
            }
        }
        let defaults = RunConfig::default();
        let variants = || {
            PARAMS
                .iter()
                .filter(|p| matches!(p.fingerprint, Fingerprint::Variant(acts) if acts(self)))
        };
        let differs = |p: &&super::param::Param| -> bool {
            let (mine, paper): (RawValue, RawValue) = ((p.get)(self), (p.get)(&defaults));
            mine != paper
        };
        if variants().any(|p| differs(&p)) {
            h.write(b"variant-v1");
            for p in variants() {
                (p.hash)(self, &mut h);
            }
        }
        h.finish()
    }

    /// The number of score windows: the last may be shorter than `bin` when `bin` does not divide `steps`.
    pub fn n_windows(&self) -> usize {
        self.steps.div_ceil(self.bin) as usize
    }

    /// What the run does differently from the paper's RGoal, in words, or `None` for the paper's agent.
    pub fn describe_variant(&self) -> Option<String> {
        let mut parts = Vec::new();
        match self.method {
            crate::agent::Method::Rgoal => {}
            crate::agent::Method::Dyna => parts.push(format!("dyna (planning {})", self.planning)),
            crate::agent::Method::Options if self.options == crate::agent::OptionPolicy::Oracle => {
                parts.push("options (oracle: shortest paths)".into())
            }
            m => parts.push(m.to_string()),
        }
        if !self.stack {
            parts.push("stackless".to_string());
        }
        if self.policy == Policy::EpsilonGreedy {
            parts.push(format!("epsilon-greedy (epsilon {})", self.epsilon));
        }
        match self.target {
            Target::Sarsa => {}
            Target::QLearning => parts.push("Q-learning target (the authors': max over the whole row)".into()),
            Target::QLearningAvailable => parts.push("Q-learning target over the available actions".into()),
        }
        if self.value == crate::agent::ValueTerm::Max {
            parts.push("V by the row's max".into());
        }
        if self.start == Start::Anywhere {
            parts.push("starts anywhere".into());
        }
        if self.beta_schedule != BetaSchedule::Constant {
            parts.push(format!(
                "beta {} from {} to {}",
                self.beta_schedule, self.beta, self.beta_end
            ));
        }
        (!parts.is_empty()).then(|| parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::param::RawValue;

    /// The agent layer cannot read the run parameters' declaration (it lies below), so its own
    /// defaults (the learning parameters, the variant, the initial values) are written a second time;
    /// this holds the two to each other.
    #[test]
    fn the_agent_defaults_are_the_run_parameters_defaults() {
        let run = RunConfig::default();
        assert_eq!(run.agent_params(), crate::agent::AgentParams::default());
        assert_eq!(run.variant(), crate::agent::Variant::default());
        assert_eq!(run.q_init(), crate::agent::QInit::default());
    }

    #[test]
    fn every_field_round_trips_through_its_param() {
        let defaults = RunConfig::default();
        for p in PARAMS {
            let mut c = RunConfig::default();
            (p.set)(&mut c, &(p.get)(&defaults)).unwrap();
            assert_eq!(c, defaults, "{}", p.name);
            // A flag's text gives the value the config key gives.
            let mut c = RunConfig::default();
            (p.set)(&mut c, &(p.parse)(&(p.show)(&defaults)).unwrap()).unwrap();
            assert_eq!(c, defaults, "{}", p.name);
        }
        // Every field of RunConfig is a param: the serde field list and PARAMS agree.
        let mut serde_keys: Vec<String> = match toml::Value::try_from(&defaults).unwrap() {
            toml::Value::Table(t) => t.keys().cloned().collect(),
            _ => unreachable!(),
        };
        let mut names: Vec<String> = PARAMS.iter().map(|p| p.name.to_string()).collect();
        names.sort();
        serde_keys.sort();
        assert_eq!(names, serde_keys);
    }

    #[test]
    fn type_errors_say_what_was_expected() {
        let find = |name: &str| PARAMS.iter().find(|p| p.name == name).unwrap();
        let mut c = RunConfig::default();
        assert_eq!(
            (find("depth").set)(&mut c, &RawValue::Float(1.5)),
            Err("expected a non-negative integer, got the number 1.5".into())
        );
        assert!(
            (find("steps").set)(&mut c, &RawValue::Int(-3))
                .unwrap_err()
                .contains("non-negative")
        );
        assert!(
            (find("alpha").set)(&mut c, &RawValue::Str("x".into()))
                .unwrap_err()
                .contains("a number")
        );
        (find("beta").set)(&mut c, &RawValue::Int(2)).unwrap();
        assert_eq!(c.beta, 2.0);
    }

    /// The fingerprints of the paper's agent and of each variant, as the hand-written fingerprint of
    /// rgoal 0.1 computed them: a declaration that changed a fingerprint would change every result.
    #[test]
    fn fingerprints_are_those_of_the_hand_written_definition() {
        let maze = Maze::parse("#####\n#m.m#\n#####\n", std::path::Path::new("t.txt")).unwrap();
        let by_hand = |c: &RunConfig| {
            let mut h = Fnv1a::new();
            h.write(b"rgoal-run-v1");
            h.write_u64(maze.fingerprint());
            for v in [
                u64::from(c.depth),
                u64::from(c.think),
                c.pretrain,
                u64::from(c.alpha.to_bits()),
                u64::from(c.beta.to_bits()),
                u64::from(c.call_cost.to_bits()),
                u64::from(c.init_value.to_bits()),
                u64::from(c.init_noise.to_bits()),
                c.near_distance.to_bits(),
                c.max_episode_steps,
                c.max_episode_virtual,
            ] {
                h.write_u64(v);
            }
            if !c.variant().is_paper() || c.start != Start::Landmark || c.beta_schedule != BetaSchedule::Constant {
                h.write(b"variant-v1");
                h.write_u64(u64::from(c.stack));
                h.write(c.policy.name().as_bytes());
                if c.policy == Policy::EpsilonGreedy {
                    h.write_u64(u64::from(c.epsilon.to_bits()));
                }
                h.write(c.target.name().as_bytes());
                h.write(c.value.name().as_bytes());
                h.write(c.start.name().as_bytes());
                h.write(c.beta_schedule.name().as_bytes());
                if c.beta_schedule != BetaSchedule::Constant {
                    h.write_u64(u64::from(c.beta_end.to_bits()));
                }
            }
            h.finish()
        };
        let d = RunConfig::default();
        let configs = [
            d.clone(),
            RunConfig {
                depth: 4,
                think: 10,
                pretrain: 2000,
                ..d.clone()
            },
            RunConfig {
                epsilon: 0.5,
                beta_end: 3.0,
                steps: 7,
                bin: 7,
                ..d.clone()
            },
            RunConfig {
                stack: false,
                ..d.clone()
            },
            RunConfig {
                policy: Policy::EpsilonGreedy,
                epsilon: 0.2,
                ..d.clone()
            },
            RunConfig {
                target: Target::QLearning,
                ..d.clone()
            },
            RunConfig {
                value: crate::agent::ValueTerm::Max,
                ..d.clone()
            },
            RunConfig {
                start: Start::Anywhere,
                ..d.clone()
            },
            RunConfig {
                beta_schedule: BetaSchedule::Geometric,
                beta: 0.5,
                beta_end: 4.0,
                ..d.clone()
            },
        ];
        for c in &configs {
            assert_eq!(c.fingerprint(&maze), by_hand(c), "{c:?}");
        }
        // steps, bin, and parameters that do not act leave the fingerprint alone.
        assert_eq!(configs[2].fingerprint(&maze), d.fingerprint(&maze));
    }
}
