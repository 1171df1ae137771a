//! The shortest-path reference behind the "best possible" line, on small hand-made maps.

use std::path::Path;

use rgoal::world::Env;
use rgoal::world::Maze;
use rgoal::world::routes::{Route, best_episodes_per_step, landmark_routes};

fn env(text: &str) -> Env {
    Env::new(Maze::parse(text, Path::new("hand.txt")).unwrap())
}

const SQRT2: f64 = std::f64::consts::SQRT_2;

#[test]
fn a_corridor_is_straight_moves() {
    let r = landmark_routes(&env("######\n#m..m#\n######\n"));
    assert_eq!(
        r[0][1],
        Route {
            straight: 3,
            diagonal: 0
        }
    );
    assert_eq!(r[0][1].cost(), 3.0);
    assert_eq!(r[1][0].steps(), 3);
    assert_eq!(r[0][0].steps(), 0);
}

#[test]
fn open_rooms_use_diagonals() {
    // Corner to corner of a 3 x 3 room: two diagonals, cost 2 sqrt 2.
    let r = landmark_routes(&env("#####\n#m..#\n#...#\n#..m#\n#####\n"));
    assert_eq!(
        r[0][1],
        Route {
            straight: 0,
            diagonal: 2
        }
    );
    assert!((r[0][1].cost() - 2.0 * SQRT2).abs() < 1e-12);
    // A knight's offset: one diagonal and one straight move.
    let r = landmark_routes(&env("#####\n#m..#\n#..m#\n#####\n"));
    assert_eq!(
        r[0][1],
        Route {
            straight: 1,
            diagonal: 1
        }
    );
    assert!((r[0][1].cost() - (1.0 + SQRT2)).abs() < 1e-12);
}

#[test]
fn diagonals_squeeze_between_wall_corners() {
    // No corner-cutting rule: the diagonal gap is one move.
    let r = landmark_routes(&env("####\n#m##\n##m#\n####\n"));
    assert_eq!(
        r[0][1],
        Route {
            straight: 0,
            diagonal: 1
        }
    );
}

#[test]
fn walls_force_a_detour_and_cost_beats_step_count() {
    // From the left landmark to the right one around a wall:
    //   #######
    //   #m#...#      straight over the top would be blocked at column 2
    //   #.#.#m#
    //   #...#.#
    //   #######
    let text = "#######\n#m#...#\n#.#.#m#\n#...#.#\n#######\n";
    let r = landmark_routes(&env(text));
    // (1,1) -> (2,1) -> (3,2) -> (2,3) -> (1,4) -> (2,5): 1 straight + 4 diagonals.
    assert_eq!(
        r[0][1],
        Route {
            straight: 1,
            diagonal: 4
        }
    );
    assert!((r[0][1].cost() - (1.0 + 4.0 * SQRT2)).abs() < 1e-12);
    assert_eq!(r[0][1], r[1][0]);
}

#[test]
fn best_score_averages_every_ordered_pair_with_start_on_goal() {
    // Two landmarks 3 apart: pairs (0,0), (0,1), (1,0), (1,1) take 0, 3, 3, 0 steps: mean 1.5.
    let e = env("######\n#m..m#\n######\n");
    assert!((best_episodes_per_step(&e) - 1.0 / 1.5).abs() < 1e-12);
}

#[test]
fn the_paper_maze_best_score() {
    let e = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let best = best_episodes_per_step(&e);
    // Routes of about 12.5 real steps on average over the 400 drawn pairs.
    assert!((0.07..0.09).contains(&best), "{best}");
    let r = landmark_routes(&e);
    for (a, row) in r.iter().enumerate() {
        for (b, route) in row.iter().enumerate() {
            assert_eq!(route, &r[b][a], "routes are symmetric");
            assert_eq!(route.steps() == 0, a == b);
        }
    }
}
