//! A long table cut to its extremes: the rows a reader looks for (the best and the worst settings), with
//! a row that says how many were left out.

/// The rows a table of the report shows at most before it is cut to its extremes: past a hundred a
/// page is read by nobody (3,000 grid points once made a 29 MB page).
pub(crate) const MAX_ROWS: usize = 4 * SHOWN;

/// How many rows of each end a cut table shows.
pub(crate) const SHOWN: usize = 25;

/// `rows` as they are if they are at most [`MAX_ROWS`]; else the [`SHOWN`] with the highest `score` and
/// the [`SHOWN`] with the lowest, highest first, with a row between them that says how many were left out.
/// Returns the rows and the count left out.
pub(crate) fn highest_and_lowest(
    mut rows: Vec<Vec<String>>,
    score: impl Fn(&[String]) -> f64,
) -> (Vec<Vec<String>>, usize) {
    if rows.len() <= MAX_ROWS {
        return (rows, 0);
    }
    let width = rows[0].len();
    // Highest first; a row without a score last.
    rows.sort_by(|a, b| score(b).total_cmp(&score(a)));
    let left_out = rows.len() - 2 * SHOWN;
    let low = rows.split_off(rows.len() - SHOWN);
    rows.truncate(SHOWN);
    let mut gap = vec![String::new(); width];
    gap[0] = format!("... {left_out} left out ...");
    rows.push(gap);
    rows.extend(low);
    (rows, left_out)
}
