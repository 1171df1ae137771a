//! Per-step throughput of the pieces of an RGoal step and of whole runs, kernel against reference.
//!
//! `cargo bench` runs them all (about 3 minutes on a 2-core machine); `cargo bench -- run` only the
//! whole runs, `cargo bench -- baselines` the baselines beside RGoal. Throughput is in elements per second: draws, updates, push/pop pairs, or real steps.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};

use rgoal::__bench::{expectation_weights, sample_weights, sample8, sample8_scalar};
use rgoal::agent::{Action, Agent, AgentParams, Method, OptionPolicy, Policy, QInit, QTable};
use rgoal::base::rng::{seeded_stream, uniform_f32};
use rgoal::policy;
use rgoal::policy::isa::{Isa, LaneWidth, Portable};
use rgoal::policy::weights::RowWeights;
use rgoal::run::{RunConfig, RunSeed, run, run_reference};
use rgoal::world::{Cell, Env, Landmark, Maze, Move};

fn paper() -> Env {
    Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).expect("run cargo bench from the repository"))
}

/// Rows like a learning agent's: values around -20 with a spread of a few units.
fn rows(n: usize, width: usize) -> Vec<Vec<f32>> {
    let mut rng = seeded_stream(1, 2, 3);
    (0..n)
        .map(|_| (0..width).map(|_| -20.0 - 5.0 * uniform_f32(&mut rng)).collect())
        .collect()
}

fn softmax(c: &mut Criterion) {
    let mut g = c.benchmark_group("softmax");
    g.throughput(Throughput::Elements(1));
    let eight = rows(256, 8);
    let eight: Vec<[f32; 8]> = eight.iter().map(|r| r.as_slice().try_into().unwrap()).collect();
    let wide = rows(256, 28);
    let mut i = 0usize;
    g.bench_function("draw, 8 live actions (kernel, SIMD)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            sample8(black_box(&eight[i]), 1.0, 0.37)
        })
    });
    g.bench_function("draw, 8 live actions (definition, lane loops)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            sample8_scalar(black_box(eight[i]), 1.0, 0.37)
        })
    });
    g.bench_function("draw, 28 live actions (landmark row)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            policy::sample_with(black_box(&wide[i]), 1.0, 0.37)
        })
    });
    g.bench_function("V expectation, 28 actions", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            policy::expectation(black_box(&wide[i]), 1.0)
        })
    });
    // The landmark rows' cached weights (policy::weights), as both agents keep them on the paper maze:
    // 8 moves and 20 calls, weights in 4 chunks; the kernel's calls are read in whole chunks.
    let mut cache = RowWeights::new(20, 1.0);
    let row_of = |i: usize| (Landmark((i / 20) as u32), Landmark((i % 20) as u32));
    for (i, r) in wide.iter().enumerate() {
        let (m, g) = row_of(i);
        cache.rebuild(m, g, r);
    }
    let calls = call_chunks(&wide);
    g.bench_function("draw, 28 actions, stored weights (definition)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let (m, g) = row_of(i);
            policy::weights::sample(black_box(cache.row(m, g)), 0.37)
        })
    });
    g.bench_function("draw, 28 actions, stored weights (kernel, SSE2)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let (m, g) = row_of(i);
            sample_weights(black_box(cache.row(m, g)), 0.37)
        })
    });
    g.bench_function("V expectation, 28 actions, stored weights (definition)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let (m, g) = row_of(i);
            policy::weights::expectation(black_box(cache.row(m, g)), &wide[i])
        })
    });
    g.bench_function("V expectation, 28 actions, stored weights (kernel, SSE2)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let (m, g) = row_of(i);
            let moves: &[f32; 8] = wide[i][..8].try_into().unwrap();
            expectation_weights(black_box(cache.row(m, g)), moves, &calls[i])
        })
    });
    g.bench_function("weight of one updated value (landmark row)", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let (m, g) = row_of(i);
            black_box(cache.set(m, g, i % 28, black_box(wide[i][i % 28])))
        })
    });
    g.finish();
}

/// The kernel's draws on every lane width this processor has (`cargo bench -- lanes`): the 8-move draw
/// from fresh weights, and the draw and the expectation over a landmark row's stored weights (8 moves
/// and 20 calls, as on the paper maze). Each is timed through one function call that is not inlined, so
/// the widths pay the same call; within a run they are inlined into the kernel's loop.
fn lanes(c: &mut Criterion) {
    let mut g = c.benchmark_group("lanes");
    g.throughput(Throughput::Elements(1));
    let eight: Vec<[f32; 8]> = rows(256, 8).iter().map(|r| r.as_slice().try_into().unwrap()).collect();
    let wide = rows(256, 28);
    let mut cache = RowWeights::new(20, 1.0);
    for (i, r) in wide.iter().enumerate() {
        cache.rebuild(Landmark((i / 20) as u32), Landmark((i % 20) as u32), r);
    }
    let calls = call_chunks(&wide);
    let data = LaneData {
        eight,
        wide,
        calls,
        cache,
    };
    lane_width(&mut g, Portable, &data);
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(isa) = rgoal::policy::isa::Avx2::detect() {
            lane_width(&mut g, isa, &data);
        }
        if let Some(isa) = rgoal::policy::isa::Avx512::detect() {
            lane_width(&mut g, isa, &data);
        }
    }
    g.finish();
}

struct LaneData {
    eight: Vec<[f32; 8]>,
    wide: Vec<Vec<f32>>,
    /// The calls of each wide row in whole chunks, as the kernel reads them.
    calls: Vec<Vec<f32>>,
    cache: RowWeights,
}

/// The 20 calls of each 28-action row padded to whole chunks (24), as the kernel's call rows are read.
fn call_chunks(wide: &[Vec<f32>]) -> Vec<Vec<f32>> {
    wide.iter()
        .map(|r| {
            let mut c = r[8..].to_vec();
            c.resize(24, 0.0);
            c
        })
        .collect()
}

fn lane_width<I: Isa>(g: &mut BenchmarkGroup<'_, WallTime>, isa: I, d: &LaneData) {
    #[inline(never)]
    fn draw8<I: Isa>(isa: I, q: &[f32; 8]) -> usize {
        isa.sample8(q, 1.0, 0.37)
    }
    #[inline(never)]
    fn draw_stored<I: Isa>(isa: I, w: &[policy::weights::Chunk]) -> usize {
        isa.sample_weights(w, 0.37)
    }
    #[inline(never)]
    fn expect_stored<I: Isa>(isa: I, w: &[policy::weights::Chunk], moves: &[f32; 8], calls: &[f32]) -> f32 {
        isa.expectation_weights(w, moves, calls)
    }
    let name = I::WIDTH.name();
    let row_of = |i: usize| (Landmark((i / 20) as u32), Landmark((i % 20) as u32));
    let mut i = 0usize;
    g.bench_function(format!("draw, 8 moves ({name})"), |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            draw8(isa, black_box(&d.eight[i]))
        })
    });
    g.bench_function(format!("draw, 28 actions, stored weights ({name})"), |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let (m, gl) = row_of(i);
            draw_stored(isa, black_box(d.cache.row(m, gl)))
        })
    });
    g.bench_function(format!("V expectation, 28 actions, stored weights ({name})"), |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            let (m, gl) = row_of(i);
            let moves: &[f32; 8] = d.wide[i][..8].try_into().unwrap();
            expect_stored(isa, black_box(d.cache.row(m, gl)), moves, &d.calls[i])
        })
    });
}

fn update_and_stack(c: &mut Criterion) {
    let env = paper();
    let mut g = c.benchmark_group("update");
    g.throughput(Throughput::Elements(1));
    let q = QTable::new(&env, QInit::default(), &mut seeded_stream(1, 1, 1));
    let mut agent = Agent::with_table(&env, AgentParams::default(), q);
    let (s, s2, g0) = (Cell(30), Cell(31), Landmark(7));
    let e = Action::Move(Move::E);
    g.bench_function("Eq. 9 for a move (reference)", |b| {
        b.iter(|| agent.update(black_box(s), g0, e, -1.0, black_box(s2), g0, e))
    });
    let call = Action::Call(Landmark(3));
    let on_landmark = env.landmark_cell(Landmark(0));
    g.bench_function("Eq. 9 for a call, V term included (reference)", |b| {
        b.iter(|| agent.update(black_box(on_landmark), g0, call, -1.0, on_landmark, Landmark(3), e))
    });
    let mut stack: Vec<Landmark> = Vec::with_capacity(100);
    g.bench_function("stack push and pop", |b| {
        b.iter(|| {
            stack.push(black_box(Landmark(5)));
            black_box(stack.pop())
        })
    });
    g.finish();
}

fn runs(c: &mut Criterion) {
    let env = paper();
    let mut g = c.benchmark_group("run");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    let seed = RunSeed { base: 1, index: 0 };
    let short = RunConfig {
        steps: 100_000,
        depth: 4,
        ..RunConfig::default()
    };
    g.throughput(Throughput::Elements(short.steps));
    g.bench_function("agent step: 100,000 steps, S = 4 (kernel)", |b| {
        b.iter(|| run(&env, &short, seed).unwrap())
    });
    // A short run pays its set-up (the table's 73,000 initial values, filled in bulk) and its first
    // visits (each landmark row's weights built when first read): what a sweep of many short runs pays
    // per run. Its steps/s against the 1M-step run's is the ratio of
    // `throughput --agents 3000 --steps 2000` to `--agents 6 --steps 1000000`.
    let tiny = RunConfig {
        steps: 2_000,
        bin: 1_000,
        depth: 4,
        ..RunConfig::default()
    };
    g.throughput(Throughput::Elements(tiny.steps));
    g.bench_function("set-up and 2,000 steps, S = 4 (kernel)", |b| {
        b.iter(|| run(&env, &tiny, seed).unwrap())
    });
    let long = RunConfig {
        steps: 1_000_000,
        depth: 4,
        ..RunConfig::default()
    };
    g.throughput(Throughput::Elements(long.steps));
    g.bench_function("1,000,000 steps, paper maze, S = 4 (kernel)", |b| {
        b.iter(|| run(&env, &long, seed).unwrap())
    });
    // The same run on every lane width this processor has (the default is the widest).
    for width in LaneWidth::available() {
        g.bench_function(
            format!("1,000,000 steps, paper maze, S = 4 (kernel, {})", width.name()),
            |b| b.iter(|| rgoal::run::run_observed_on(width, &env, &long, seed, &mut ()).unwrap()),
        );
    }
    g.bench_function("1,000,000 steps, paper maze, S = 4 (reference)", |b| {
        b.iter(|| run_reference(&env, &long, seed, &mut ()).unwrap())
    });
    // Two variants, both on the kernel: the stackless agent and epsilon-greedy.
    let stackless = RunConfig {
        stack: false,
        ..long.clone()
    };
    g.bench_function("1,000,000 steps, paper maze, S = 4, stackless (kernel)", |b| {
        b.iter(|| run(&env, &stackless, seed).unwrap())
    });
    let greedy = RunConfig {
        policy: Policy::EpsilonGreedy,
        ..long.clone()
    };
    g.bench_function("1,000,000 steps, paper maze, S = 4, epsilon-greedy (kernel)", |b| {
        b.iter(|| run(&env, &greedy, seed).unwrap())
    });
    g.finish();
}

/// The baselines' runs beside RGoal's on the paper maze, 300,000 steps each (`cargo bench -- baselines`):
/// each method's real steps per second under the same schedule, RGoal's reference implementation the
/// like-for-like one (a baseline has only its reference implementation).
fn baselines(c: &mut Criterion) {
    let env = paper();
    let mut g = c.benchmark_group("baselines");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6));
    let seed = RunSeed { base: 1, index: 0 };
    let base = RunConfig {
        steps: 300_000,
        bin: 100_000,
        ..RunConfig::default()
    };
    g.throughput(Throughput::Elements(base.steps));
    g.bench_function("rgoal, S = 100 (kernel)", |b| {
        b.iter(|| run(&env, &base, seed).unwrap())
    });
    g.bench_function("rgoal, S = 100 (reference)", |b| {
        b.iter(|| run_reference(&env, &base, seed, &mut ()).unwrap())
    });
    let methods = [
        ("all-goals", Method::AllGoals, 0, 0, OptionPolicy::Learned),
        ("dyna, planning 5", Method::Dyna, 0, 5, OptionPolicy::Learned),
        ("options", Method::Options, 1, 0, OptionPolicy::Learned),
        ("options, oracle", Method::Options, 1, 0, OptionPolicy::Oracle),
        ("maxq", Method::Maxq, 1, 0, OptionPolicy::Learned),
    ];
    for (name, method, depth, planning, options) in methods {
        let config = RunConfig {
            method,
            depth,
            planning,
            options,
            ..base.clone()
        };
        g.bench_function(name, |b| b.iter(|| run(&env, &config, seed).unwrap()));
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: they need system fonts, and the numbers are what matters here.
    config = Criterion::default().without_plots();
    targets = softmax, lanes, update_and_stack, runs, baselines
}
criterion_main!(benches);
