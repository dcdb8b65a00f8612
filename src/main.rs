//! The `mech` command line: argument parsing, reading files, and printing
//! reports and diagnostics. All behaviour lives in the library's session.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};

use mech::repl::progress::TerminalProgress;
use mech::session::output::{json, text};
use mech::session::{Mode, Report, Session};
use mech::syntax::diagnostic::{Diagnostic, Diagnostics};
use mech::syntax::render::render;
use mech::syntax::span::Span;
use mech::{Method, RunSettings, SearchSettings};

/// What `mech --help` prints after the options.
const AFTER_LONG_HELP: &str = "\
Examples:
  mech                                      start the REPL
  mech run examples/double_pendulum.mech    derive, print and simulate as the file says
  mech eom examples/pendulum.mech --latex   the equations of motion as LaTeX
  mech simulate examples/kepler.mech --t-end 20 --dt 0.1 --csv orbit.csv
  mech help body                            how to write a rigid body

Exit status:
  0  success
  1  a problem in the model or a command, or a failed run (the message is on
     stderr with FILE:LINE:COLUMN and the offending source underlined)
  2  bad command-line usage, including `mech help` on an unknown topic

Environment:
  NO_COLOR      when set, no colour even on a terminal
  MECH_HISTORY  the REPL's history file (default $XDG_DATA_HOME/mech/history,
                else ~/.local/share/mech/history)

Numbers carry no units: mech uses whatever consistent units the model's
parameters are in (SI gives times in s and frequencies in rad/s).
Documentation: README.md and docs/*.md in the source tree; `mech help TOPIC`
for the language.";

/// mech — equations of motion, simulations and normal modes from a Lagrangian
///
/// A model file declares generalized coordinates, parameters and a Lagrangian
/// (or T and V, or particles and rigid bodies in a gravity field, with
/// constraints, forces and dissipation); mech derives the Euler–Lagrange
/// equations symbolically, compiles them to machine code and answers questions
/// about the motion: the equations, conserved quantities, equilibria and their
/// stability, normal modes, simulations. Run without arguments for the
/// interactive REPL; `mech help` explains the language.
#[derive(Parser)]
#[command(
    name = "mech",
    version,
    propagate_version = true,
    disable_help_subcommand = true,
    verbatim_doc_comment,
    after_help = "`mech help` lists the language's statements and commands; `--help` shows examples.",
    after_long_help = AFTER_LONG_HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Cmd>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Start the interactive REPL, optionally loading a file first (also what `mech` alone does)
    ///
    /// Type model statements and commands one at a time, in the language of a .mech
    /// file; each command answers at once. `:help` lists everything, Tab completes,
    /// Up and Down recall history (kept across sessions), `:load FILE` and
    /// `:reload` read files, `:quit` or Ctrl-D leaves, and Ctrl-C stops a long
    /// simulation. With standard input from a pipe, lines are read plainly and the
    /// exit status is 1 if any of them failed.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech repl examples/pendulum.mech     the REPL with a model loaded
  printf 'coord x\\nL = 1/2*x'\"'\"'^2 - 1/2*x^2\\neom\\n' | mech repl"
    )]
    Repl {
        /// A .mech file to load first; `:reload` reads it again after you edit it
        file: Option<PathBuf>,
    },
    /// Execute a file's statements and commands in order
    ///
    /// Every statement builds the model and every command (eom, conserved,
    /// equilibria, modes, simulate, plot, export, …) prints its report on stdout as
    /// it comes. A file with no commands just loads. The first error stops the run
    /// with exit status 1; the reports before it are kept.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech run examples/bead_on_hoop.mech
  mech run examples/pendulum.mech --set l=2 --set theta=0.3
  mech run examples/kepler.mech --json > kepler.json"
    )]
    Run {
        #[command(flatten)]
        model: ModelArgs,
    },
    /// Parse, resolve and derive a model; report errors only
    ///
    /// Reads the model statements (the file's commands are not run), resolves every
    /// name, checks types and derives the equations of motion. Prints `FILE: ok` on
    /// stderr and exits 0, or prints every error found and exits 1. Useful in
    /// editors and scripts.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Example:
  mech check model.mech && mech run model.mech"
    )]
    Check {
        /// The .mech file
        file: PathBuf,
    },
    /// Print the equations of motion M(q) q'' = F(q, q', t)
    ///
    /// One equation per coordinate, simplified, followed (when the mass matrix
    /// allows it symbolically) by the equations solved for the accelerations. The
    /// file's commands are not run.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech eom examples/double_pendulum.mech
  mech eom examples/pendulum.mech --latex > eom.tex
  mech eom examples/pendulum.mech --json | jq .mass_matrix"
    )]
    Eom {
        #[command(flatten)]
        model: ModelArgs,
        /// Print a LaTeX `aligned` block instead of text
        #[arg(verbatim_doc_comment, long, conflicts_with = "json")]
        latex: bool,
    },
    /// List the equilibria (or, with cyclic coordinates, the steady motions), their stability and frequencies
    ///
    /// Searches the whole configuration space with Newton's method from many
    /// starting points: angles over one period, other coordinates over ±3 times the
    /// largest parameter or initial value. Each equilibrium is printed with its
    /// coordinates, its stability (stable, marginal, unstable), the angular
    /// frequencies ω of small oscillations (rad/s when the parameters are SI) and,
    /// when unstable, the growth rate (1/s). With cyclic coordinates, their momenta
    /// are held at their initial values and the steady motions are listed; with
    /// constraints, the search and the frequencies are on the constraint manifold.
    /// The file's commands are not run; write `equilibria x in A..B` or
    /// `equilibria p_phi = P` in a file to choose ranges or momenta.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech equilibria examples/double_pendulum.mech
  mech equilibria examples/bead_on_hoop.mech --set w=5
  mech equilibria examples/conical_pendulum.mech --json
  mech equilibria examples/cartesian_pendulum.mech"
    )]
    Equilibria {
        #[command(flatten)]
        model: ModelArgs,
    },
    /// Print the normal modes about the first stable equilibrium (or steady motion)
    ///
    /// Linearizes the equations of motion about the first stable equilibrium found
    /// by the default search (the first marginal one if none is stable) and prints
    /// each mode's angular frequency ω, frequency f = ω/2π, period and shape,
    /// sorted by ω. Write `modes N` in a file to pick another equilibrium.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech modes examples/coupled_oscillators.mech
  mech modes examples/chain.mech --set k=4 --json"
    )]
    Modes {
        #[command(flatten)]
        model: ModelArgs,
    },
    /// Integrate the equations of motion from the initial state
    ///
    /// Starts at t = 0 from the file's `init` (with any --set applied) and
    /// integrates to --t-end, then prints the final state, the steps taken and,
    /// when the energy is conserved, its drift. The file's commands are not run. A
    /// run that blows up stops with exit status 1 and keeps the trajectory up to
    /// that point (written by --csv). Times are in the model's units (s when the
    /// parameters are SI).
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech simulate examples/pendulum.mech --t-end 10
  mech simulate examples/double_pendulum.mech --t-end 30 --dt 0.01 --csv run.csv
  mech simulate examples/kepler.mech --t-end 100 --method gauss4 --dt 0.01 --json"
    )]
    Simulate {
        #[command(flatten)]
        model: ModelArgs,
        /// Final time (required); the run starts at t = 0
        #[arg(verbatim_doc_comment, long = "t-end", value_name = "T")]
        t_end: f64,
        /// Sampling interval of the stored trajectory [default: every accepted step]
        ///
        /// Adaptive methods sample their dense output, so DT does not change the steps
        /// taken; fixed-step methods step by DT (default T/1000).
        #[arg(verbatim_doc_comment, long, value_name = "DT")]
        dt: Option<f64>,
        /// Integrator: dop853, rk45, taylor (adaptive), rk4, verlet, gauss4 (fixed step; verlet and gauss4 symplectic)
        ///
        /// verlet needs a constant mass matrix and velocity-independent forces; gauss4
        /// suits any conservative model over long times; taylor (order from the
        /// tolerance, 19 at 1e-15) suits tight tolerances, for models without constraints.
        #[arg(verbatim_doc_comment, long, value_name = "M", value_enum, default_value_t = MethodArg::Dop853)]
        method: MethodArg,
        /// Relative error tolerance per step of the adaptive methods
        #[arg(verbatim_doc_comment, long, value_name = "R", default_value = "1e-9")]
        rtol: f64,
        /// Absolute error tolerance per step of the adaptive methods (gauss4: its iteration floor)
        #[arg(verbatim_doc_comment, long, value_name = "A", default_value = "1e-9")]
        atol: f64,
        /// Write the trajectory to this CSV file: t, every q, every q' (one row per sample)
        #[arg(verbatim_doc_comment, long, value_name = "OUT")]
        csv: Option<PathBuf>,
    },
    /// Find the extremal of the file's functional ∫L dx between the ends its `extremize` gives
    ///
    /// Loads the model (`along x`, `coord y`, `L = …` the integrand) and runs each
    /// `extremize from x = a, y = … to x = b, y = …` command of the file (its other
    /// commands are not run): a two-point boundary-value problem, solved by
    /// collocation with error control, with no initial guess asked. Prints the
    /// value of the functional, the multipliers of `subject to integral G = c as
    /// name`, the first integrals, the mesh and the error; --json prints
    /// {"value", "multipliers", "integrals", "nodes", "residual", "path": {"x":
    /// [...], "y": [...]}} (several commands: {"extremals": [...]}).
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech extremize examples/brachistochrone.mech
  mech extremize examples/catenary.mech --json | jq .multipliers
  mech extremize examples/brachistochrone.mech --set h=20"
    )]
    Extremize {
        #[command(flatten)]
        model: ModelArgs,
    },
    /// Run a command at many values of a parameter, in parallel; one row per value
    ///
    /// Loads the model (the file's commands are not run) and runs COMMAND at STEPS
    /// evenly spaced values of the parameter P from A to B (ends included), on every
    /// core (RAYON_NUM_THREADS limits the threads). COMMAND is `equilibria` unless
    /// given: `equilibria [x in a..b]` (a bifurcation diagram: the branches are followed
    /// and their folds, pitchforks and Hopf points located), `modes [N]`, `simulate T
    /// [options]` (final state, energy and its drift) or `simulate T … period [q]`.
    /// --shard i/N runs only the i-th of N contiguous slices of the values (i from 1),
    /// so that a job array covers a large sweep: the slices' CSV files, each with its
    /// header, concatenate (headers dropped but the first) to the whole sweep's.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech sweep examples/bead_hoop_sweep.mech w 2 5 --steps 200 --csv bead.csv
  mech sweep examples/bead_hoop_sweep.mech w 2 5 --steps 200 --shard 2/4 --csv part2.csv
  mech sweep model.mech A 0.1 3 --steps 60 --command 'simulate 20 period' --csv periods.csv"
    )]
    Sweep {
        #[command(flatten)]
        model: ModelArgs,
        /// The parameter swept (a `param` of the model)
        parameter: String,
        /// The first value
        #[arg(allow_negative_numbers = true)]
        from: f64,
        /// The last value
        #[arg(allow_negative_numbers = true)]
        to: f64,
        /// How many values, ends included
        #[arg(long, value_name = "N", default_value_t = 50)]
        steps: usize,
        /// The command run at each value, as written in a .mech file
        #[arg(long, value_name = "COMMAND", default_value = "equilibria")]
        command: String,
        /// Only slice I of N of the values (I from 1 to N)
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Write the rows to this CSV file
        #[arg(long, value_name = "OUT")]
        csv: Option<PathBuf>,
    },
    /// Explain a statement, command or topic of the language (the REPL's `:help`)
    ///
    /// Without TOPIC, lists the subcommands, every model statement, command, REPL
    /// command and help topic with a one-line summary. With TOPIC, prints its forms
    /// and an example; for a subcommand it prints the subcommand's --help. An
    /// unknown TOPIC exits with status 2 and the closest topics suggested.
    #[command(
        verbatim_doc_comment,
        after_help = "\
Examples:
  mech help
  mech help constraint
  mech help expressions"
    )]
    Help {
        /// A statement, command, subcommand or topic: `body`, `simulate`, `run`, `expressions`
        topic: Option<String>,
    },
}

/// What every subcommand that loads a model takes: the file, values to
/// change, and whether to print JSON.
#[derive(Args)]
struct ModelArgs {
    /// The .mech file
    file: PathBuf,
    /// Change a parameter, or an initial value (`theta=0.3`, `theta'=1`), before the first command
    ///
    /// Repeatable. The value is a number or a constant expression, with a unit
    /// if you like (`--set l="50 cm"`: in a model with units it must be a
    /// length); a `set` command in the file still changes it afterwards.
    /// An unknown name is an error.
    #[arg(verbatim_doc_comment, long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Print one JSON document on stdout instead of text (`run`: {"outputs": [...]}, one entry per command)
    #[arg(long)]
    json: bool,
}

/// The integrators, as named on the command line.
#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// Dormand–Prince 8(5,3), adaptive (the default).
    Dop853,
    /// Dormand–Prince 5(4), adaptive.
    Rk45,
    /// Classical Runge–Kutta 4, fixed step.
    Rk4,
    /// Störmer–Verlet, fixed step, symplectic (separable systems).
    Verlet,
    /// 2-stage Gauss–Legendre, fixed step, symplectic.
    Gauss4,
    /// Taylor series of high order, adaptive (models without constraints).
    Taylor,
}

impl MethodArg {
    fn method(self) -> Method {
        match self {
            MethodArg::Dop853 => Method::Dop853,
            MethodArg::Rk45 => Method::Dopri5,
            MethodArg::Rk4 => Method::Rk4,
            MethodArg::Verlet => Method::Verlet,
            MethodArg::Gauss4 => Method::Gauss4,
            MethodArg::Taylor => Method::Taylor,
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let colour = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let mut session = Session::new(Mode::Script);
    let result = match cli.command {
        None => return mech::repl::run(None),
        Some(Cmd::Repl { file }) => return mech::repl::run(file),
        Some(Cmd::Help { topic }) => return help(topic.as_deref()),
        Some(Cmd::Run { model }) => run(&mut session, &model),
        Some(Cmd::Check { file }) => load_model(&mut session, &file).map(|()| {
            eprintln!("{}: ok", file.display());
        }),
        Some(Cmd::Eom { model, latex }) => eom(&mut session, &model, latex),
        Some(Cmd::Equilibria { model }) => analysis(&mut session, &model, false),
        Some(Cmd::Modes { model }) => analysis(&mut session, &model, true),
        Some(Cmd::Extremize { model }) => extremize(&mut session, &model),
        Some(Cmd::Sweep { model, parameter, from, to, steps, command, shard, csv }) => {
            let line = SweepLine { parameter, from, to, steps, command, csv };
            match sweep(&mut session, &model, &line, shard.as_deref()) {
                Err(Usage(message)) => {
                    eprintln!("error: {message}");
                    return ExitCode::from(2);
                }
                Ok(result) => result,
            }
        }
        Some(Cmd::Simulate { model, t_end, dt, method, rtol, atol, csv }) => {
            let settings = RunSettings {
                t_end,
                dt,
                method: Some(method.method()),
                rtol,
                atol,
                canonical: false,
                events: Vec::new(),
                inputs: Vec::new(),
            };
            simulate(&mut session, &model, settings, csv.as_deref())
        }
    };
    let code = match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(diagnostics) => {
            eprint!("{}", render(session.sources(), &diagnostics, colour));
            ExitCode::from(1)
        }
    };
    // The process is about to exit and the OS takes its memory back at
    // once: freeing the arenas, kernels and runs one by one would only add
    // to the wall time (a tenth of a short `mech run`). Every output has
    // been written and flushed by now.
    std::mem::forget(session);
    code
}

/// `mech help [TOPIC]`: the REPL's help table (one text for both), with the
/// subcommands listed first. A subcommand that is not in the table prints
/// its `--help`; one that is (`simulate`) prints the entry and its
/// command-line usage. An unknown topic is bad usage: exit status 2.
fn help(topic: Option<&str>) -> ExitCode {
    use mech::repl::help;
    let style = help::Style { colour: std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none() };
    let styled = |s: clap::builder::StyledStr| if style.colour { s.ansi().to_string() } else { s.to_string() };
    let mut cli = Cli::command();
    cli.build();
    let subcommands: Vec<(String, String)> = cli
        .get_subcommands()
        .map(|c| (c.get_name().to_string(), c.get_about().map(ToString::to_string).unwrap_or_default()))
        .collect();
    let Some(topic) = topic.map(str::trim).filter(|t| !t.is_empty()) else {
        let rows = subcommands.iter().map(|(name, about)| (name.as_str(), about.as_str())).collect();
        emit(&help::overview_with(
            &style,
            &[("Command line (`mech COMMAND --help` for its options)", rows)],
            "Run `mech help NAME` for the forms of one and an example.",
        ));
        return ExitCode::SUCCESS;
    };
    let subcommand = cli.find_subcommand_mut(topic);
    match (help::find(topic), subcommand) {
        (Some(entry), subcommand) => {
            let mut text = help::detail(entry, &style);
            if let Some(sub) = subcommand {
                let usage = styled(sub.render_usage());
                let usage = usage.trim_start_matches("Usage: ").trim_end();
                text.push_str(&format!(
                    "{}\n  {usage}\n  (`mech {topic} --help` for its options)\n",
                    style.bold("command line:")
                ));
            }
            emit(&text);
            ExitCode::SUCCESS
        }
        (None, Some(sub)) => {
            emit(&styled(sub.render_long_help()));
            ExitCode::SUCCESS
        }
        (None, None) => {
            let names: Vec<&str> = subcommands.iter().map(|(name, _)| name.as_str()).collect();
            let near = help::suggestions(topic, &names);
            let mut d = Diagnostic::error_unlocated(format!("there is no help on `{topic}`"));
            d = if near.is_empty() {
                d.with_hint("`mech help` lists every subcommand, statement, command and topic")
            } else {
                d.with_hint(format!("did you mean {}? `mech help` lists them all", help::or_list(&near)))
            };
            let colour = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
            eprint!("{}", render(&mech::syntax::source::Sources::new(), &Diagnostics::from(d), colour));
            ExitCode::from(2)
        }
    }
}

/// Reads a model file into the session's sources; invalid UTF-8 is a
/// located error.
fn read_source(session: &mut Session, path: &Path) -> Result<mech::syntax::source::SourceId, Diagnostics> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| Diagnostics::from(Diagnostic::error_unlocated(format!("cannot read `{name}`: {e}"))))?;
    match String::from_utf8(bytes) {
        Ok(text) => Ok(session.add_source(name, text)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let lossy = String::from_utf8_lossy(e.as_bytes()).into_owned();
            let id = session.add_source(name, lossy);
            let end = at + 1;
            Err(Diagnostics::from(
                Diagnostic::error(Span::new(id, at, end), "the file is not valid UTF-8")
                    .with_hint("save the file as UTF-8"),
            ))
        }
    }
}

fn load_model(session: &mut Session, path: &Path) -> Result<(), Diagnostics> {
    let id = read_source(session, path)?;
    session.load_model_only(id)
}

/// As [`load_model`], for a subcommand about motion: a file of constants
/// alone is an error.
fn load_motion(session: &mut Session, path: &Path, command: &'static str) -> Result<(), Diagnostics> {
    let id = read_source(session, path)?;
    session.load_model_only(id)?;
    session.require_coordinates(id, command)
}

/// Each `--set NAME=VALUE` is read as the command `set NAME = VALUE`, so a
/// value may be an expression and carry a unit (`--set l="50 cm"`), checked
/// against the quantity's dimension, and errors point into the option.
fn apply_sets(session: &mut Session, sets: &[String]) -> Result<(), Diagnostics> {
    for s in sets {
        let fail = |msg: String| Diagnostics::from(Diagnostic::error_unlocated(msg));
        let (name, value) = s.split_once('=').ok_or_else(|| fail(format!("`--set {s}`: expected NAME=VALUE")))?;
        if s.contains(['\n', '\r']) {
            return Err(fail(format!("`--set {s}`: one value per `--set`, on one line")));
        }
        let id = session.add_source(format!("--set {s}"), format!("set {} = {}", name.trim(), value.trim()));
        session.run_source(id, &mut |_, _| {})?;
    }
    Ok(())
}

fn run(session: &mut Session, args: &ModelArgs) -> Result<(), Diagnostics> {
    let id = read_source(session, &args.file)?;
    if !args.set.is_empty() {
        session.load_model_only(id)?;
        apply_sets(session, &args.set)?;
        session.clear_model();
    }
    session.set_progress(Box::new(TerminalProgress::on_stderr()));
    let mut outputs: Vec<serde_json::Value> = Vec::new();
    let mut json_error: Option<Diagnostic> = None;
    let result = session.run_source(id, &mut |_, report: Report| {
        if args.json {
            match json::render(&report) {
                Ok(v) => outputs.push(v),
                Err(e) => json_error = Some(Diagnostic::error_unlocated(e.to_string())),
            }
        } else {
            emit(&text::render(&report));
        }
    });
    if args.json {
        emitln(&serde_json::to_string_pretty(&serde_json::json!({"outputs": outputs})).unwrap_or_default());
    }
    result?;
    match json_error {
        Some(d) => Err(d.into()),
        None => Ok(()),
    }
}

/// `mech eom`: the equations as text, LaTeX or JSON.
fn eom(session: &mut Session, args: &ModelArgs, latex: bool) -> Result<(), Diagnostics> {
    load_motion(session, &args.file, "eom")?;
    apply_sets(session, &args.set)?;
    let report = Report::Eom(session.engine().eom().map_err(|e| mech::Error::from(e).to_diagnostics(None))?);
    if latex {
        emit(&text::eom_latex(&report).unwrap_or_default());
        Ok(())
    } else {
        print_report(&report, args.json)
    }
}

/// Prints a report as JSON or text.
fn print_report(report: &Report, as_json: bool) -> Result<(), Diagnostics> {
    if as_json {
        let v = json::render(report).map_err(|e| Diagnostics::from(Diagnostic::error_unlocated(e.to_string())))?;
        emitln(&serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        emit(&text::render(report));
    }
    Ok(())
}

/// `mech equilibria` and `mech modes`: the default search of the model, ignoring the file's commands.
fn analysis(session: &mut Session, args: &ModelArgs, modes: bool) -> Result<(), Diagnostics> {
    load_motion(session, &args.file, if modes { "modes" } else { "equilibria" })?;
    apply_sets(session, &args.set)?;
    let settings = SearchSettings::default();
    let engine = session.engine_mut();
    let report = if modes {
        engine.modes(&settings, None).map(Report::Modes)
    } else {
        engine.equilibria(&settings).map(Report::Equilibria)
    };
    print_report(&report.map_err(|e| e.to_diagnostics(None))?, args.json)
}

/// `mech extremize`: the file's `extremize` commands on its model.
fn extremize(session: &mut Session, args: &ModelArgs) -> Result<(), Diagnostics> {
    let id = read_source(session, &args.file)?;
    session.load_model_only(id)?;
    session.require_coordinates(id, "extremize")?;
    apply_sets(session, &args.set)?;
    let reports = session.extremize_commands(id)?;
    match &reports[..] {
        [report] => print_report(report, args.json),
        _ if args.json => {
            let mut all = Vec::new();
            for r in &reports {
                all.push(json::render(r).map_err(|e| Diagnostics::from(Diagnostic::error_unlocated(e.to_string())))?);
            }
            emitln(&serde_json::to_string_pretty(&serde_json::json!({"extremals": all})).unwrap_or_default());
            Ok(())
        }
        _ => {
            for r in &reports {
                print_report(r, false)?;
            }
            Ok(())
        }
    }
}

fn usage(message: String) -> Diagnostics {
    Diagnostics::from(Diagnostic::error_unlocated(message))
}

fn simulate(
    session: &mut Session,
    args: &ModelArgs,
    settings: RunSettings,
    csv: Option<&Path>,
) -> Result<(), Diagnostics> {
    if let Some((name, v)) = settings.invalid_setting() {
        let flag = name.replace('_', "-");
        return Err(usage(format!("`--{flag} {v}` must be a positive finite number")));
    }
    load_motion(session, &args.file, "simulate")?;
    apply_sets(session, &args.set)?;
    let mut progress = TerminalProgress::on_stderr();
    let report = session.engine_mut().simulate(&settings, &mut progress).map_err(|e| e.to_diagnostics(None))?;
    if let Some(csv) = csv {
        let text = session.trajectory_csv(&[])?;
        std::fs::write(csv, text).map_err(|e| usage(format!("cannot write `{}`: {e}", csv.display())))?;
    }
    let report = Report::Simulation(report);
    print_report(&report, args.json)?;
    match report.stopped_run() {
        Some(run) => {
            let kept = match csv {
                Some(csv) => format!("the trajectory up to that point is in `{}`", csv.display()),
                None => "`--csv FILE` writes the trajectory up to that point".to_string(),
            };
            Err(usage(format!("{} ({kept})", text::stop_failure(run))))
        }
        None => Ok(()),
    }
}

/// A command-line mistake (exit status 2).
struct Usage(String);

/// What `mech sweep` runs, as given on the command line.
struct SweepLine {
    parameter: String,
    from: f64,
    to: f64,
    steps: usize,
    command: String,
    csv: Option<PathBuf>,
}

/// `mech sweep`: the sweep written as a `sweep` command and run on the model.
fn sweep(
    session: &mut Session,
    args: &ModelArgs,
    line: &SweepLine,
    shard: Option<&str>,
) -> Result<Result<(), Diagnostics>, Usage> {
    let shard = match shard {
        None => None,
        Some(text) => {
            let parsed = text.split_once('/').and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
            match parsed {
                Some((index, count)) if index >= 1 && index <= count => Some(mech::engine::Shard { index, count }),
                _ => return Err(Usage(format!("`--shard {text}`: expected I/N with 1 <= I <= N, e.g. `--shard 2/8`"))),
            }
        }
    };
    for (name, v) in [("FROM", line.from), ("TO", line.to)] {
        if !v.is_finite() {
            return Err(Usage(format!("{name} `{v}` must be a finite number")));
        }
    }
    if line.steps == 0 {
        return Err(Usage("`--steps 0`: a sweep takes at least one value".into()));
    }
    let csv = match &line.csv {
        None => String::new(),
        Some(path) => {
            let path = path.display().to_string();
            if path.contains('"') || path.contains('\n') {
                return Err(Usage(format!("`--csv {path}`: the file name cannot contain `\"` or a newline")));
            }
            format!(" to \"{path}\"")
        }
    };
    if line.command.contains('\n') {
        return Err(Usage("`--command` is one command on one line".into()));
    }
    let text = format!(
        "sweep {} in ({:?})..({:?}) steps {} {}{csv}",
        line.parameter, line.from, line.to, line.steps, line.command
    );
    Ok((|| {
        load_motion(session, &args.file, "sweep")?;
        apply_sets(session, &args.set)?;
        session.set_shard(shard);
        session.set_progress(Box::new(TerminalProgress::on_stderr()));
        let id = session.add_source("<command line>", text);
        let mut failure = None;
        session.run_source(id, &mut |_, report: Report| {
            if let Err(e) = print_report(&report, args.json) {
                failure = Some(e);
            }
        })?;
        failure.map_or(Ok(()), Err)
    })())
}

/// Writes to stdout; a closed pipe (`mech run … | head`) ends the program
/// quietly instead of panicking.
fn emit(text: &str) {
    let mut out = std::io::stdout().lock();
    if out.write_all(text.as_bytes()).and_then(|()| out.flush()).is_err() {
        std::process::exit(0);
    }
}

fn emitln(text: &str) {
    emit(text);
    emit("\n");
}
