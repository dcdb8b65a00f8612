//! The `mech` command line: argument parsing, reading files, and printing
//! reports and diagnostics. All behaviour lives in the library's session.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

use mech::session::output::{json, text};
use mech::session::{Mode, Report, Session};
use mech::syntax::diagnostic::{Diagnostic, Diagnostics};
use mech::syntax::render::render;
use mech::syntax::span::Span;

/// mech — equations of motion, simulations and normal modes from a Lagrangian.
///
/// A model file declares generalized coordinates, parameters and a
/// Lagrangian (or T and V, or particles); mech derives the Euler–Lagrange
/// equations symbolically, compiles them to machine code and answers
/// questions about the motion. Run without arguments for the REPL.
#[derive(Parser)]
#[command(name = "mech", version, about, long_about = None, propagate_version = true, disable_help_subcommand = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Cmd>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Start the interactive REPL, optionally loading a file first (also what `mech` alone does).
    Repl {
        /// A .mech file to load (`:reload` reads it again).
        file: Option<PathBuf>,
    },
    /// Execute a file's statements and commands in order.
    Run {
        /// The .mech file.
        file: PathBuf,
        /// Change a parameter or initial value before running (NAME=VALUE; repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Print one JSON document with every command's output.
        #[arg(long)]
        json: bool,
    },
    /// Parse, resolve and derive a model; report errors only.
    Check {
        /// The .mech file.
        file: PathBuf,
    },
    /// Print the equations of motion M(q) q'' = F(q, q', t).
    Eom {
        /// The .mech file.
        file: PathBuf,
        /// Print LaTeX.
        #[arg(long, conflicts_with = "json")]
        latex: bool,
        /// Print JSON (SPEC §6).
        #[arg(long)]
        json: bool,
    },
    /// List the equilibria (or, with cyclic coordinates, the steady motions), their stability and frequencies.
    Equilibria {
        /// The .mech file.
        file: PathBuf,
        /// Change a parameter or initial value (NAME=VALUE; repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Print JSON (SPEC §6).
        #[arg(long)]
        json: bool,
    },
    /// Print the normal modes about the first stable equilibrium (or steady motion).
    Modes {
        /// The .mech file.
        file: PathBuf,
        /// Change a parameter or initial value (NAME=VALUE; repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Print JSON (SPEC §6).
        #[arg(long)]
        json: bool,
    },
    /// Integrate the equations of motion from the initial state.
    Simulate {
        /// The .mech file.
        file: PathBuf,
        /// Final time.
        #[arg(long = "t-end", value_name = "T")]
        t_end: f64,
        /// Sampling interval of the stored trajectory (default: every step).
        #[arg(long)]
        dt: Option<f64>,
        /// Integrator: dop853 (default), rk45, rk4, verlet, gauss4.
        #[arg(long, default_value = "dop853")]
        method: String,
        /// Relative tolerance (adaptive methods).
        #[arg(long, default_value_t = 1e-9)]
        rtol: f64,
        /// Absolute tolerance (adaptive methods).
        #[arg(long, default_value_t = 1e-9)]
        atol: f64,
        /// Write the trajectory to this CSV file.
        #[arg(long, value_name = "OUT")]
        csv: Option<PathBuf>,
        /// Change a parameter or initial value (NAME=VALUE; repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Print one JSON document (SPEC §6).
        #[arg(long)]
        json: bool,
    },
    /// Explain a statement, command or topic of the language (`mech help` lists them all).
    Help {
        /// A statement, command, subcommand or topic: `body`, `simulate`, `run`, `expressions`.
        topic: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let colour = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let mut session = Session::new(Mode::Script);
    let result = match cli.command {
        None => return mech::repl::run(None),
        Some(Cmd::Repl { file }) => return mech::repl::run(file),
        Some(Cmd::Help { topic }) => return help(topic.as_deref()),
        Some(Cmd::Run { file, set, json }) => run(&mut session, &file, &set, json),
        Some(Cmd::Check { file }) => load_model(&mut session, &file).map(|()| {
            eprintln!("{}: ok", file.display());
        }),
        Some(Cmd::Eom { file, latex, json }) => load_model(&mut session, &file).and_then(|()| {
            let cmd = mech::syntax::ast::Command {
                kind: mech::syntax::ast::CommandKind::Eom,
                span: Span::new(mech::syntax::source::SourceId(0), 0, 0),
            };
            let report = session.execute(&cmd)?;
            if latex {
                emit(&text::eom_latex(&report).unwrap_or_default());
                Ok(())
            } else if json {
                print_json(&report)
            } else {
                emit(&text::render(&report));
                Ok(())
            }
        }),
        Some(Cmd::Equilibria { file, set, json }) => analysis(&mut session, &file, &set, json, false),
        Some(Cmd::Modes { file, set, json }) => analysis(&mut session, &file, &set, json, true),
        Some(Cmd::Simulate { file, t_end, dt, method, rtol, atol, csv, set, json }) => {
            simulate(&mut session, &file, SimulateArgs { t_end, dt, method, rtol, atol, csv, set, json })
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(diagnostics) => {
            eprint!("{}", render(&session.sources, &diagnostics, colour));
            ExitCode::from(1)
        }
    }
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

fn apply_sets(session: &mut Session, sets: &[String]) -> Result<(), Diagnostics> {
    for s in sets {
        let fail = |msg: String| Diagnostics::from(Diagnostic::error_unlocated(msg));
        let (name, value) = s.split_once('=').ok_or_else(|| fail(format!("`--set {s}`: expected NAME=VALUE")))?;
        let value: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| fail(format!("`--set {s}`: `{}` is not a finite number", value.trim())))?;
        session.set_override(name.trim(), value).map_err(fail)?;
    }
    Ok(())
}

fn run(session: &mut Session, path: &Path, sets: &[String], as_json: bool) -> Result<(), Diagnostics> {
    let id = read_source(session, path)?;
    if !sets.is_empty() {
        session.load_model_only(id)?;
        apply_sets(session, sets)?;
        session.clear_model();
    }
    let mut outputs: Vec<serde_json::Value> = Vec::new();
    let mut json_error: Option<Diagnostic> = None;
    let result = session.run_source(id, &mut |_, report: Report| {
        if as_json {
            match json::render(&report) {
                Ok(v) => outputs.push(v),
                Err(e) => json_error = Some(Diagnostic::error_unlocated(e.to_string())),
            }
        } else {
            emit(&text::render(&report));
        }
    });
    if as_json {
        emitln(&serde_json::to_string_pretty(&serde_json::json!({"outputs": outputs})).unwrap_or_default());
    }
    result?;
    match json_error {
        Some(d) => Err(d.into()),
        None => Ok(()),
    }
}

fn print_json(report: &Report) -> Result<(), Diagnostics> {
    let v = json::render(report).map_err(|e| Diagnostics::from(Diagnostic::error_unlocated(e.to_string())))?;
    emitln(&serde_json::to_string_pretty(&v).unwrap_or_default());
    Ok(())
}

/// `mech equilibria` and `mech modes`: the default search of the model, ignoring the file's commands.
fn analysis(
    session: &mut Session,
    path: &Path,
    sets: &[String],
    as_json: bool,
    modes: bool,
) -> Result<(), Diagnostics> {
    load_model(session, path)?;
    apply_sets(session, sets)?;
    let settings = mech::session::analysis::SearchSettings::default();
    let report = if modes {
        Report::Modes(session.modes_report(&settings, None, None)?)
    } else {
        Report::Equilibria(session.equilibria_report(&settings, None)?)
    };
    if as_json {
        print_json(&report)
    } else {
        print!("{}", text::render(&report));
        Ok(())
    }
}

struct SimulateArgs {
    t_end: f64,
    dt: Option<f64>,
    method: String,
    rtol: f64,
    atol: f64,
    csv: Option<PathBuf>,
    set: Vec<String>,
    json: bool,
}

fn usage(message: String) -> Diagnostics {
    Diagnostics::from(Diagnostic::error_unlocated(message))
}

fn simulate(session: &mut Session, path: &Path, args: SimulateArgs) -> Result<(), Diagnostics> {
    use mech::numeric::ode::Method;
    let method = Method::from_name(&args.method).ok_or_else(|| {
        usage(format!("unknown method `{}`: choose dop853, rk45, rk4, verlet or gauss4", args.method))
    })?;
    for (name, v) in [("--t-end", args.t_end), ("--rtol", args.rtol), ("--atol", args.atol)] {
        if !v.is_finite() || v < 0.0 || (name != "--t-end" && v == 0.0) {
            return Err(usage(format!("`{name} {v}` must be a positive finite number")));
        }
    }
    if let Some(dt) = args.dt.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
        return Err(usage(format!("`--dt {dt}` must be a positive finite number")));
    }
    load_model(session, path)?;
    apply_sets(session, &args.set)?;
    let settings = mech::session::simulate::RunSettings {
        t_end: args.t_end,
        dt: args.dt,
        method,
        rtol: args.rtol,
        atol: args.atol,
    };
    let report = session.run_simulation(&settings, None)?;
    if let Some(csv) = &args.csv {
        let sim = session.last_run().cloned().ok_or_else(|| usage("no trajectory".into()))?;
        let text = session.trajectory_csv(&sim, &[])?;
        std::fs::write(csv, text).map_err(|e| usage(format!("cannot write `{}`: {e}", csv.display())))?;
    }
    if args.json {
        print_json(&report)?;
    } else {
        emit(&text::render(&report));
    }
    match report.failure() {
        Some(message) => {
            let kept = match &args.csv {
                Some(csv) => format!("the trajectory up to that point is in `{}`", csv.display()),
                None => "`--csv FILE` writes the trajectory up to that point".to_string(),
            };
            Err(usage(format!("{message} ({kept})")))
        }
        None => Ok(()),
    }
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
