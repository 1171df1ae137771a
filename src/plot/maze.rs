//! The maze as a picture (like the paper's Fig. 4), optionally with a route drawn on it.

use plotters::prelude::*;

use super::format::{Draw, Format, render};
use super::{FONT, PlotError, colour};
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
    /// Where the call was made.
    pub cell: Cell,
    /// The landmark called.
    pub callee: Landmark,
    /// The stack depth after the call.
    pub depth: usize,
}

/// A route to draw: its stretches in order, its calls, and whether it reached the goal.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteTrace {
    /// The episode's start landmark.
    pub start: Landmark,
    /// The episode's goal landmark.
    pub goal: Landmark,
    /// The route's stretches, each under one subgoal.
    pub stretches: Vec<Stretch>,
    /// The calls made on the way.
    pub calls: Vec<CallMark>,
    /// Whether the route reached the goal.
    pub reached: bool,
    /// Real steps taken.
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
    render(&MazeFigure { maze, title, route }, Format::Png)
}

/// The maze, titled, and a route on it if there is one, as a figure.
struct MazeFigure<'a> {
    maze: &'a Maze,
    title: &'a str,
    route: Option<&'a RouteTrace>,
}

impl MazeFigure<'_> {
    /// The side of a cell in pixels: the maze fits in 1400 pixels, a cell between 4 and 56.
    fn cell(&self) -> i32 {
        (1400 / self.maze.width().max(self.maze.height())).clamp(4, 56) as i32
    }
}

impl Draw for MazeFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let cell = self.cell();
        let (gw, gh) = (self.maze.width() as i32 * cell, self.maze.height() as i32 * cell);
        let legend_w = if self.route.is_some() { 460 } else { 0 };
        ((gw + 60 + legend_w) as u32, (gh + 130) as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let (maze, title, route) = (self.maze, self.title, self.route);
        let cell = self.cell();
        let gw = maze.width() as i32 * cell;
        let h = self.size().1;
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
            draw_route(root, maze, r, cell, &centre)?;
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
            // The call labels last, each where it overlaps no other label, no landmark, no line of the route and no S or G,
            // inside the maze's side of the figure.
            let bounds = Rect {
                x0: 2,
                y0: 72,
                x1: ox + gw + 26,
                y1: h as i32 - 2,
            };
            let mut avoid: Vec<Rect> = maze
                .landmarks()
                .map(|l| {
                    let (x, y) = centre(maze.landmark_cell(l));
                    Rect::around((x, y), (cell as f64 * 0.36) as i32 + 1)
                })
                .collect();
            // The route's lines, sampled every 3 pixels.
            for st in &r.stretches {
                let pts: Vec<(i32, i32)> = st.cells.iter().map(|&c| centre(c)).collect();
                for seg in pts.windows(2) {
                    let (p, q) = (seg[0], seg[1]);
                    let n = ((q.0 - p.0).abs().max((q.1 - p.1).abs()) / 3).max(1);
                    avoid.extend((0..=n).map(|k| {
                        Rect::around(
                            (p.0 + (q.0 - p.0) * k / n, p.1 + (q.1 - p.1) * k / n),
                            (cell / 14).max(1),
                        )
                    }));
                }
            }
            for l in [r.start, r.goal] {
                let (x, y) = centre(maze.landmark_cell(l));
                avoid.push(Rect {
                    x0: x - cell / 2,
                    y0: y + cell / 2 - 2,
                    x1: x - cell / 2 + cell / 2,
                    y1: y + cell,
                });
            }
            draw_call_labels(root, r, cell, &centre, bounds, avoid)?;
            draw_legend(root, r, (ox + gw + 30, oy))?;
        }
        Ok(())
    }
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
    colour(seen.iter().position(|&l| l == s.subgoal).unwrap_or(0) % 7).into()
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
        // Calls made on the same cell get nested rings.
        let ring = ring_radius(r, k, cell);
        root.draw(&Circle::new((x, y), ring, call_colour(r, call).stroke_width(3)))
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

/// The radius of the ring of call `k`: calls made on the same cell get nested rings.
fn ring_radius(r: &RouteTrace, k: usize, cell: i32) -> i32 {
    let nth = r.calls[..k].iter().filter(|c| c.cell == r.calls[k].cell).count() as i32;
    (cell as f64 * 0.5) as i32 + 3 * nth
}

/// The colour of a call: its callee's stretch's.
fn call_colour(r: &RouteTrace, call: &CallMark) -> RGBColor {
    r.stretches
        .iter()
        .find(|s| s.subgoal == call.callee && s.depth == call.depth)
        .map_or(BLACK, |s| stretch_colour(r, s))
}

/// A rectangle in pixels, its corners included.
#[derive(Copy, Clone, Debug, PartialEq)]
struct Rect {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl Rect {
    fn around((x, y): (i32, i32), r: i32) -> Rect {
        Rect {
            x0: x - r,
            y0: y - r,
            x1: x + r,
            y1: y + r,
        }
    }

    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 <= o.x1 && o.x0 <= self.x1 && self.y0 <= o.y1 && o.y0 <= self.y1
    }

    fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.y0 >= o.y0 && self.x1 <= o.x1 && self.y1 <= o.y1
    }
}

/// Labels each call `C<callee> d<depth>` beside its ring on a white box: at the first of eight places
/// around the ring (then the same places further out) whose box lies inside `bounds` and overlaps no
/// label placed before it and nothing of `avoid` (landmarks, the route, S and G); failing that, the first place that only keeps clear
/// of the other labels and inside the bounds (a label with no such place, which takes dozens of calls
/// on a few cells, is left out). Returns the boxes, for the test of the layout.
fn draw_call_labels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    r: &RouteTrace,
    cell: i32,
    centre: &dyn Fn(Cell) -> (i32, i32),
    bounds: Rect,
    avoid: Vec<Rect>,
) -> Result<Vec<Rect>, PlotError>
where
    DB::ErrorType: 'static,
{
    let font = (FONT, (cell as f64 * 0.38).max(11.0)).into_font();
    let mut placed: Vec<Rect> = Vec::new();
    for (k, call) in r.calls.iter().enumerate() {
        let (x, y) = centre(call.cell);
        let ring = ring_radius(r, k, cell);
        let text = format!("C{} d{}", call.callee.0, call.depth);
        let (w, h) = root
            .estimate_text_size(&text, &TextStyle::from(font.clone()))
            .map_err(|e| PlotError(e.to_string()))?;
        let (w, h) = (w as i32 + 4, h as i32 + 2);
        let candidates: Vec<Rect> = (0..6)
            .flat_map(|far| {
                let d = ring + 3 + far * h;
                [
                    (x + d, y - h / 2),
                    (x - d - w, y - h / 2),
                    (x - w / 2, y - d - h),
                    (x - w / 2, y + d),
                    (x + d * 7 / 10, y - d * 7 / 10 - h),
                    (x + d * 7 / 10, y + d * 7 / 10),
                    (x - d * 7 / 10 - w, y - d * 7 / 10 - h),
                    (x - d * 7 / 10 - w, y + d * 7 / 10),
                ]
            })
            .map(|(bx, by)| Rect {
                x0: bx,
                y0: by,
                x1: bx + w,
                y1: by + h,
            })
            .collect();
        let free = |b: &Rect, strict: bool| {
            b.inside(&bounds)
                && !placed.iter().any(|p| p.overlaps(b))
                && !(strict && avoid.iter().any(|a| a.overlaps(b)))
        };
        let Some(b) = candidates
            .iter()
            .find(|b| free(b, true))
            .or_else(|| candidates.iter().find(|b| free(b, false)))
            .copied()
        else {
            continue;
        };
        root.draw(&Rectangle::new([(b.x0, b.y0), (b.x1, b.y1)], WHITE.mix(0.85).filled()))
            .map_err(|e| PlotError(e.to_string()))?;
        root.draw(&Text::new(
            text,
            (b.x0 + 2, b.y0 + 1),
            font.clone().color(&call_colour(r, call)),
        ))
        .map_err(|e| PlotError(e.to_string()))?;
        placed.push(b);
    }
    Ok(placed)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: labels of calls made at one landmark were stacked into each other, and a label at the
    /// right edge of the maze was clipped by the legend's side.
    #[test]
    fn call_labels_never_overlap_and_stay_inside() {
        crate::plot::register_fonts();
        let maze = Maze::load(std::path::Path::new("maps/paper-fig4.txt")).unwrap();
        let l = |i: u32| Landmark(i);
        let at = |i: u32| maze.landmark_cell(l(i));
        // Seven calls at one landmark by the right wall and three at its neighbour.
        let mut calls: Vec<CallMark> = (0..7)
            .map(|k| CallMark {
                cell: at(9),
                callee: l(10 + k),
                depth: 1 + k as usize,
            })
            .collect();
        calls.extend((0..3).map(|k| CallMark {
            cell: at(13),
            callee: l(k),
            depth: 1,
        }));
        let route = RouteTrace {
            start: l(9),
            goal: l(13),
            stretches: vec![Stretch {
                subgoal: l(13),
                depth: 0,
                cells: vec![at(9), at(13)],
            }],
            calls,
            reached: true,
            steps: 10,
        };
        let cell = 56;
        let centre = |c: Cell| {
            let p = maze.pos(c);
            (30 + p.col as i32 * cell + cell / 2, 90 + p.row as i32 * cell + cell / 2)
        };
        let bounds = Rect {
            x0: 2,
            y0: 72,
            x1: 30 + maze.width() as i32 * cell + 26,
            y1: 90 + maze.height() as i32 * cell + 30,
        };
        let (w, h) = (bounds.x1 as u32 + 500, bounds.y1 as u32 + 10);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let boxes = draw_call_labels(&root, &route, cell, &centre, bounds, Vec::new()).unwrap();
        assert_eq!(boxes.len(), 10, "every label is placed");
        for (i, a) in boxes.iter().enumerate() {
            assert!(a.inside(&bounds), "label {i} at {a:?} leaves {bounds:?}");
            for (j, b) in boxes[..i].iter().enumerate() {
                assert!(!a.overlaps(b), "labels {j} and {i} overlap: {b:?} {a:?}");
            }
        }
    }
}
