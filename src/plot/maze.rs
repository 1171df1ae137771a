//! The maze as a picture (like the paper's Fig. 4), optionally with a route drawn on it.

use plotters::prelude::*;

use super::{FONT, PlotError, colour, encode_png, register_fonts};
use crate::world::{Cell, Landmark, Maze, Tile};

/// One stretch of a route under one subgoal.
#[derive(Clone, Debug, PartialEq)]
pub struct Stretch {
    /// The subgoal in effect: the subroutine being run (the episode's goal at the top level).
    pub subgoal: Landmark,
    /// The stack depth while it runs.
    pub depth: usize,
    /// The cells visited, the first being where the stretch began.
    pub cells: Vec<Cell>,
}

/// A call on a route: where it was made, which subroutine, and the depth after it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CallMark {
    pub cell: Cell,
    pub callee: Landmark,
    pub depth: usize,
}

/// A route to draw: its stretches in order, its calls, and whether it reached the goal.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteTrace {
    pub start: Landmark,
    pub goal: Landmark,
    pub stretches: Vec<Stretch>,
    pub calls: Vec<CallMark>,
    pub reached: bool,
    pub steps: u64,
}

const WALL: RGBColor = RGBColor(60, 60, 70);
const FLOOR: RGBColor = RGBColor(250, 250, 247);
const GRID: RGBColor = RGBColor(225, 225, 220);
const LANDMARK: RGBColor = RGBColor(255, 236, 179);

/// Draws `maze` as PNG bytes: walls, floor, and the landmarks numbered as the map numbers them; with a
/// route, its stretches coloured by subroutine, its calls ringed and labelled with the callee and the
/// stack depth, and a legend.
pub fn render_maze(maze: &Maze, title: &str, route: Option<&RouteTrace>) -> Result<Vec<u8>, PlotError> {
    register_fonts();
    let cell = (1400 / maze.width().max(maze.height())).clamp(4, 56) as i32;
    let (gw, gh) = (maze.width() as i32 * cell, maze.height() as i32 * cell);
    let legend_w = if route.is_some() { 460 } else { 0 };
    let (w, h) = ((gw + 60 + legend_w) as u32, (gh + 130) as u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        root.draw(&Text::new(title.to_string(), (30, 25), (FONT, 36).into_font()))?;
        let (ox, oy) = (30, 90);
        let centre = |c: Cell| {
            let p = maze.pos(c);
            (ox + p.col as i32 * cell + cell / 2, oy + p.row as i32 * cell + cell / 2)
        };
        for row in 0..maze.height() as i64 {
            for col in 0..maze.width() as i64 {
                let (x, y) = (ox + col as i32 * cell, oy + row as i32 * cell);
                let fill = match maze.tile(row, col) {
                    Tile::Wall => WALL,
                    Tile::Floor => FLOOR,
                    Tile::Landmark => LANDMARK,
                };
                root.draw(&Rectangle::new([(x, y), (x + cell, y + cell)], fill.filled()))?;
                if cell >= 12 {
                    root.draw(&Rectangle::new([(x, y), (x + cell, y + cell)], GRID.stroke_width(1)))?;
                }
            }
        }
        if let Some(r) = route {
            draw_route(&root, maze, r, cell, &centre)?;
        }
        // Landmarks on top, numbered.
        let font_px = (cell as f64 * 0.45).max(9.0);
        for l in maze.landmarks() {
            let (x, y) = centre(maze.landmark_cell(l));
            root.draw(&Circle::new(
                (x, y),
                (cell as f64 * 0.36) as i32,
                RGBColor(120, 90, 0).stroke_width(2),
            ))?;
            if cell >= 14 {
                let style = TextStyle::from((FONT, font_px).into_font()).color(&BLACK).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    ),
                );
                root.draw(&Text::new(l.0.to_string(), (x, y), style))?;
            }
        }
        if let Some(r) = route {
            draw_legend(&root, r, (ox + gw + 30, oy))?;
        }
        root.present()?;
    }
    Ok(encode_png(&buf, w, h))
}

/// The colour of a stretch: black at the top level, else one colour per subroutine (its landmark).
fn stretch_colour(r: &RouteTrace, s: &Stretch) -> RGBColor {
    if s.depth == 0 {
        return BLACK;
    }
    let mut seen: Vec<Landmark> = Vec::new();
    for t in r.stretches.iter().filter(|t| t.depth > 0) {
        if !seen.contains(&t.subgoal) {
            seen.push(t.subgoal);
        }
    }
    colour(seen.iter().position(|&l| l == s.subgoal).unwrap_or(0) % 7)
}

fn draw_route<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    maze: &Maze,
    r: &RouteTrace,
    cell: i32,
    centre: &dyn Fn(Cell) -> (i32, i32),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let width = (cell / 7).max(2) as u32;
    for s in &r.stretches {
        let pts: Vec<(i32, i32)> = s.cells.iter().map(|&c| centre(c)).collect();
        if pts.len() >= 2 {
            root.draw(&PathElement::new(pts, stretch_colour(r, s).stroke_width(width)))
                .map_err(|e| PlotError(e.to_string()))?;
        }
    }
    for (k, call) in r.calls.iter().enumerate() {
        let (x, y) = centre(call.cell);
        // Calls made on the same cell get nested rings and stacked labels.
        let nth = r.calls[..k].iter().filter(|c| c.cell == call.cell).count() as i32;
        let ring = (cell as f64 * 0.5) as i32 + 3 * nth;
        let label_y = y - ring - 4 + nth * (cell as f64 * 0.42).max(12.0) as i32;
        let c = r
            .stretches
            .iter()
            .find(|s| s.subgoal == call.callee && s.depth == call.depth)
            .map_or(BLACK, |s| stretch_colour(r, s));
        root.draw(&Circle::new((x, y), ring, c.stroke_width(3)))
            .map_err(|e| PlotError(e.to_string()))?;
        root.draw(&Text::new(
            format!("C{} d{}", call.callee.0, call.depth),
            (x + ring + 2, label_y),
            (FONT, (cell as f64 * 0.38).max(11.0)).into_font().color(&c),
        ))
        .map_err(|e| PlotError(e.to_string()))?;
    }
    let mark = |l: Landmark, text: &str| -> Result<(), PlotError> {
        let (x, y) = centre(maze.landmark_cell(l));
        root.draw(&Text::new(
            text.to_string(),
            (x - cell / 2, y + cell / 2),
            (FONT, (cell as f64 * 0.5).max(12.0)).into_font(),
        ))
        .map_err(|e| PlotError(e.to_string()))
    };
    mark(r.start, "S")?;
    mark(r.goal, "G")?;
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    r: &RouteTrace,
    (x, y): (i32, i32),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let font = (FONT, 22).into_font();
    let line = |k: i32, text: String, c: RGBColor| -> Result<(), PlotError> {
        let yy = y + k * 32;
        root.draw(&PathElement::new(
            vec![(x, yy + 10), (x + 36, yy + 10)],
            c.stroke_width(5),
        ))
        .map_err(|e| PlotError(e.to_string()))?;
        root.draw(&Text::new(text, (x + 48, yy), font.clone()))
            .map_err(|e| PlotError(e.to_string()))
    };
    let status = if r.reached { "reached" } else { "did not reach" };
    line(0, format!("landmark {} to {}: {status} G", r.start.0, r.goal.0), WHITE)?;
    line(1, format!("{} real steps, {} calls", r.steps, r.calls.len()), WHITE)?;
    line(2, format!("top level: goal {} (depth 0)", r.goal.0), BLACK)?;
    let mut k = 3;
    let mut shown: Vec<(Landmark, usize)> = Vec::new();
    for s in r.stretches.iter().filter(|s| s.depth > 0) {
        if shown.contains(&(s.subgoal, s.depth)) || k > 24 {
            continue;
        }
        shown.push((s.subgoal, s.depth));
        line(
            k,
            format!("subroutine to {} (depth {})", s.subgoal.0, s.depth),
            stretch_colour(r, s),
        )?;
        k += 1;
    }
    line(k + 1, "rings: calls, labelled C<callee> d<depth>".into(), WHITE)?;
    Ok(())
}
