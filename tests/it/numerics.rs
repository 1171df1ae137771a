//! Numerical safety over the parameter ranges of the reliability issue: for beta from 0.001 to 100 and
//! call costs from -100 to 0, with and without thought-mode, every Q value stays finite (the masked
//! entries aside, which stay exactly where they began) and no run fails.

use rgoal::agent::Observer;
use rgoal::agent::QTable;
use rgoal::run::{RunConfig, RunSeed, run_observed};
use rgoal::world::Env;
use rgoal::world::Maze;

/// Keeps the first and last tables of a run.
#[derive(Default)]
struct Tables {
    first: Option<QTable>,
    last: Option<QTable>,
}

impl Observer for Tables {
    const TRANSITIONS: bool = false;
    fn wants_tables(&self) -> bool {
        true
    }
    fn run_start(&mut self, q: &QTable) {
        self.first = Some(q.clone());
    }
    fn run_end(&mut self, q: &QTable) {
        self.last = Some(q.clone());
    }
}

#[test]
fn q_values_stay_finite_for_extreme_beta_and_call_cost() {
    let maze = Maze::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/maps/paper-fig4.txt"
    )))
    .unwrap();
    let env = Env::new(maze);
    let mut checked = 0;
    for beta in [0.001, 0.01, 1.0, 10.0, 100.0] {
        for call_cost in [-100.0, -10.0, -1.0, 0.0] {
            for (depth, think) in [(4, 0), (100, 2)] {
                let config = RunConfig {
                    steps: 20_000,
                    bin: 2_000,
                    depth,
                    think,
                    beta,
                    call_cost,
                    ..RunConfig::default()
                };
                let mut tables = Tables::default();
                let what = format!("beta {beta}, call cost {call_cost}, S = {depth}, T = {think}");
                let result = run_observed(&env, &config, RunSeed { base: 7, index: 0 }, &mut tables)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                assert_eq!(result.counters.steps, 20_000, "{what}");
                let (first, last) = (tables.first.unwrap(), tables.last.unwrap());
                for (i, (&a, &b)) in first.values().iter().zip(last.values()).enumerate() {
                    if a == f32::NEG_INFINITY {
                        assert_eq!(b, f32::NEG_INFINITY, "{what}: masked entry {i} became {b}");
                    } else {
                        assert!(b.is_finite(), "{what}: entry {i} became {b}");
                        // Values are (minus) costs of routes: bounded by a few thousand per unit of cost.
                        assert!(b.abs() < 1e7, "{what}: entry {i} is {b}");
                    }
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 40);
}
