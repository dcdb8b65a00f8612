//! What is wrong with a command as written, before the engine is asked:
//! [`CommandError`], located at the part of the command at fault. (What the
//! engine refuses is an [`crate::Error`], put at the command by the session.)

use crate::syntax::diagnostic::{Code, Diagnostic};
use crate::syntax::span::Span;

/// A command that cannot run as written.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CommandError {
    /// A command while the model typed so far is not complete.
    #[error("the model is not complete yet: {what}")]
    ModelNotComplete {
        /// What is missing (the model stage's first message).
        what: String,
        /// The model stage's hints.
        hints: Vec<String>,
    },
    /// A command about motion on a model of constants alone.
    #[error("`{command}` needs coordinates, and this model has none: only constants")]
    NeedsCoordinates {
        /// The command's keyword.
        command: &'static str,
    },
    /// A script file that holds nothing.
    #[error("`{name}` is empty: no model to load")]
    EmptyFile {
        /// The file's name.
        name: String,
    },
    /// `simulate` to a negative time.
    #[error("the final time must not be negative")]
    NegativeFinalTime,
    /// An option that must be positive (`dt`, `rtol`, `atol`).
    #[error("{what} must be positive")]
    NotPositive {
        /// The option.
        what: String,
    },
    /// A search range whose ends are the wrong way round.
    #[error("the range {lo}..{hi} for `{coordinate}` is empty")]
    EmptySearchRange {
        /// The coordinate.
        coordinate: String,
        /// The lower end written.
        lo: f64,
        /// The upper end written.
        hi: f64,
    },
    /// A plot range whose ends are the wrong way round.
    #[error("the range {lo} to {hi} is empty")]
    EmptyPlotRange {
        /// The lower end written.
        lo: f64,
        /// The upper end written.
        hi: f64,
    },
    /// `modes N` with N not a positive whole number.
    #[error("`{number}` is not an equilibrium number")]
    NotAnEquilibriumNumber {
        /// The number given.
        number: f64,
    },
    /// `sweep … steps N` with N not a whole number from 1.
    #[error("a sweep takes a whole number of values from 1, not `{steps}`")]
    SweepSteps {
        /// The number given.
        steps: f64,
    },
    /// `sweep … plot y vs x` with x not the swept parameter.
    #[error("a sweep is plotted against its parameter `{parameter}`, not `{name}`")]
    SweepAgainst {
        /// The abscissa given.
        name: String,
        /// The swept parameter.
        parameter: String,
    },
    /// `sweep … plot y` with y not a column of the rows.
    #[error("`{name}` is not a column of this sweep")]
    UnknownSweepColumn {
        /// The name given.
        name: String,
        /// The columns that can be plotted.
        columns: Vec<String>,
    },
    /// A vector where a plotted expression must be a scalar.
    #[error("a plotted expression must be a scalar, not a vector")]
    PlottedVector,
    /// A vector where an exported column must be a scalar.
    #[error("an exported column must be a scalar")]
    ExportedVector,
    /// A vector where a value given with `set` must be a number.
    #[error("expected a scalar value")]
    SetVector,
    /// `animate` to a file that is not a GIF.
    #[error("an animation is written as a GIF, not `{path}`")]
    NotAGif {
        /// The file name given.
        path: String,
    },
    /// `fps` out of range.
    #[error("`fps` must be between 1 and 50, not {fps}")]
    FramesPerSecond {
        /// The rate given.
        fps: f64,
    },
    /// `duration` not positive.
    #[error("`duration` must be positive")]
    DurationNotPositive,
    /// `poincare … n N` with N not a whole number from 1.
    #[error("the number of points must be a whole number from 1, not {count}")]
    NotAPointCount {
        /// The number given.
        count: f64,
    },
    /// `plot poincare … grid N` with N not a whole number in range.
    #[error("the grid of `plot poincare` must be a whole number from 1 to {max}, not {grid}")]
    NotAGridSize {
        /// The number given.
        grid: f64,
        /// The largest allowed.
        max: usize,
    },
    /// `plot poincare` stopped (Ctrl-C) before any orbit was done: nothing to draw.
    #[error("interrupted before any orbit was done, so nothing was drawn")]
    NoOrbitDone,
    /// `poincare … to FILE` with a file that is neither CSV nor a figure.
    #[error("a Poincaré section is written as `.csv` (its points) or `.png`/`.svg` (a figure), not `{path}`")]
    SectionFile {
        /// The file name given.
        path: String,
    },
    /// An end of `extremize` names another variable than the model's independent one.
    #[error("the ends are given in `{found}`, but the model's independent variable is `{expected}`")]
    WrongIndependent {
        /// The model's independent variable.
        expected: String,
        /// What the end names.
        found: String,
    },
    /// `print … at NAME = v` with NAME not the independent variable.
    #[error("`print … at {found} = …` needs the independent variable, `{independent}`")]
    PrintAtNotIndependent {
        /// What was written.
        found: String,
        /// `t`, or the variable of `along x`.
        independent: String,
    },
    /// An end of `extremize` gives a value to something that is not a coordinate.
    #[error("`{name}` is not a coordinate of the model")]
    EndNotCoordinate {
        /// The name given.
        name: String,
        /// The coordinates.
        coordinates: Vec<String>,
    },
    /// An end of `extremize` gives a coordinate twice.
    #[error("`{name}` is given twice at this end")]
    EndGivenTwice {
        /// The coordinate.
        name: String,
    },
    /// An end of `extremize` leaves a coordinate out.
    #[error("this end does not say where `{name}` is")]
    EndMissing {
        /// The coordinate.
        name: String,
    },
    /// `mech extremize FILE` on a file without an `extremize` command.
    #[error("`{name}` has no `extremize` command")]
    NoExtremize {
        /// The file.
        name: String,
    },
    /// `extremize … mesh N` with N not a whole number from 2.
    #[error("the mesh must be a whole number of intervals from 2, not {count}")]
    NotAMesh {
        /// The number given.
        count: f64,
    },
    /// A file could not be written.
    #[error("cannot write `{path}`: {reason}")]
    CannotWrite {
        /// The file.
        path: String,
        /// What the system said.
        reason: String,
    },
    /// A plot file name with an extension plots are not written in.
    #[error("{0}")]
    PlotFormat(crate::plot::PlotError),
    /// A plot that could not be written or drawn.
    #[error("{0}")]
    Plot(#[from] crate::plot::PlotError),
}

impl CommandError {
    /// The stable code of this kind of error.
    pub fn code(&self) -> Code {
        Code(match self {
            CommandError::ModelNotComplete { .. } => "model-not-complete",
            CommandError::EmptyFile { .. } => "empty-file",
            CommandError::NeedsCoordinates { .. } => "no-coordinates",
            CommandError::NegativeFinalTime | CommandError::NotPositive { .. } => "bad-option",
            CommandError::EmptySearchRange { .. } | CommandError::EmptyPlotRange { .. } => "empty-range",
            CommandError::NotAnEquilibriumNumber { .. } => "not-an-equilibrium-number",
            CommandError::SweepSteps { .. } => "bad-option",
            CommandError::SweepAgainst { .. } | CommandError::UnknownSweepColumn { .. } => "bad-sweep-plot",
            CommandError::PlottedVector | CommandError::ExportedVector | CommandError::SetVector => "not-a-scalar",
            CommandError::NotAGif { .. } | CommandError::FramesPerSecond { .. } | CommandError::DurationNotPositive => {
                "bad-animation"
            }
            CommandError::NotAPointCount { .. } | CommandError::NotAGridSize { .. } => "bad-option",
            CommandError::NoOrbitDone => "stopped-early",
            CommandError::SectionFile { .. } => "bad-plot-file",
            CommandError::CannotWrite { .. } => "cannot-write",
            CommandError::PrintAtNotIndependent { .. } => "bad-print-place",
            CommandError::WrongIndependent { .. }
            | CommandError::EndNotCoordinate { .. }
            | CommandError::EndGivenTwice { .. }
            | CommandError::EndMissing { .. } => "bad-ends",
            CommandError::NotAMesh { .. } => "bad-option",
            CommandError::NoExtremize { .. } => "no-extremize",
            CommandError::PlotFormat(_) => "bad-plot-file",
            CommandError::Plot(_) => "plot-failed",
        })
    }

    /// The diagnostic at `span` (unlocated for an empty file).
    pub fn at(&self, span: Span) -> Diagnostic {
        let d = match self {
            CommandError::EmptyFile { .. } | CommandError::NoExtremize { .. } => {
                Diagnostic::error_unlocated(self.to_string())
            }
            _ => Diagnostic::error(span, self.to_string()),
        };
        let mut d = d.with_code(self.code());
        for hint in self.hints() {
            d = d.with_hint(hint);
        }
        d
    }

    fn hints(&self) -> Vec<String> {
        let hint = match self {
            CommandError::ModelNotComplete { hints, .. } => return hints.clone(),
            CommandError::NeedsCoordinates { .. } => {
                "declare the generalized coordinates (`coord theta: angle`) and a Lagrangian (`L = …`, or particles); with constants alone `print`, `set`, `inertia` and `principal` work"
            }
            CommandError::EmptyFile { .. } => {
                "a model declares `coord …` and `L = …` (or particles); see examples/pendulum.mech"
            }
            CommandError::EmptySearchRange { .. } => "write the lower end first, e.g. `x in -5..5`",
            CommandError::EmptyPlotRange { .. } => "write `from LOW to HIGH`",
            CommandError::NotAnEquilibriumNumber { .. } => {
                "`modes N` takes the number printed by `equilibria` (1, 2, …)"
            }
            CommandError::PlottedVector => "plot components, e.g. `plot r.y vs r.x` for the path of a point",
            CommandError::ExportedVector => "export components, e.g. `r.x, r.y`",
            CommandError::NotAGif { .. } => "give a file name ending in `.gif`",
            CommandError::NotAPointCount { .. } => "write e.g. `n 500`",
            CommandError::NotAGridSize { .. } => "write e.g. `grid 6` (6 × 6 starts)",
            CommandError::SectionFile { .. } => "write e.g. `to \"section.csv\"` or `to \"section.png\"`",
            CommandError::FramesPerSecond { .. } => "GIF viewers do not show more than 50 frames per second",
            CommandError::SweepSteps { .. } => {
                "write e.g. `steps 200` (the ends count: `steps 11` over 0..1 is 0, 0.1, …, 1)"
            }
            CommandError::SweepAgainst { parameter, .. } => {
                return vec![format!("write `plot … vs {parameter}`, or leave out `vs`")];
            }
            CommandError::UnknownSweepColumn { columns, .. } => {
                return vec![format!("the columns are {}", crate::engine::error::list(columns.iter()))];
            }
            CommandError::PlotFormat(_) => "write e.g. `to \"out.png\"` or `to \"out.svg\"`",
            CommandError::PrintAtNotIndependent { independent, .. } => {
                return vec![format!(
                    "`print` evaluates along the last run, at a value of `{independent}`: write `at {independent} = …`"
                )];
            }
            CommandError::WrongIndependent { expected, .. } => {
                return vec![format!("write each end as `{expected} = …, y = …` (the model says `along {expected}`)")];
            }
            CommandError::EndNotCoordinate { coordinates, .. } => {
                return vec![format!("the coordinates are {}", crate::engine::error::list(coordinates.iter()))];
            }
            CommandError::EndMissing { name } => {
                return vec![format!("write `{name} = …`, or `{name} free` for the natural boundary condition")];
            }
            CommandError::NotAMesh { .. } => "write e.g. `mesh 40`",
            CommandError::NoExtremize { .. } => {
                "write the ends in the file: `extremize from x = 0, y = 0 to x = 1, y = 1`"
            }
            CommandError::Plot(crate::plot::PlotError::Io { .. }) => "check that the folder exists and is writable",
            CommandError::Plot(crate::plot::PlotError::UnsupportedFormat { .. }) => {
                "plots are `.png` or `.svg`; animations are `.gif`"
            }
            _ => return Vec::new(),
        };
        vec![hint.to_string()]
    }
}
