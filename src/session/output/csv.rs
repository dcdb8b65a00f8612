//! Trajectory tables as CSV: a header row, then one row per sample, every
//! number written so that it reads back to the same `f64`.

use crate::engine::run::TrajectoryTable;

/// The table as CSV text (column names containing `,` should be quoted by the caller).
pub fn render(table: &TrajectoryTable) -> String {
    let mut out = table.header.join(",") + "\n";
    for row in &table.rows {
        let cells: Vec<String> = row.iter().map(|x| format!("{x}")).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}
