//! Lowering of `sweep`: the parameter and its range, the command run per
//! value (lowered as any command is), and what is done with the rows.

use pest::iterators::Pair;

use super::super::ast::{Command, Sweep, SweepPlot};
use super::{Lower, Lowered, Rule, child, parts};

impl Lower {
    /// `sweep_cmd`: `sweep P in a..b [steps N] COMMAND [to "FILE"] [plot … vs P [to "FILE"]]`.
    pub(super) fn lower_sweep_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<Sweep> {
        let mut parts = parts(pair);
        let parameter = self.lower_ident(&child(&mut parts, "grammar: sweep names a parameter"));
        let from = self.lower_value(child(&mut parts, "grammar: sweep has a first value"))?;
        let to = self.lower_value(child(&mut parts, "grammar: sweep has a last value"))?;
        let (mut steps, mut command, mut then, mut csv, mut plot) = (None, None, None, None, None);
        for part in parts {
            match part.as_rule() {
                Rule::sweep_steps => {
                    steps = Some(self.lower_value(child(&mut super::parts(part), "grammar: steps has a number"))?);
                }
                Rule::swept => {
                    let mut commands = super::parts(part);
                    let first = child(&mut commands, "grammar: a sweep runs a command");
                    command = Some(Box::new(self.lower_swept_command(first)?));
                    if let Some(next) = commands.next() {
                        then = Some(Box::new(self.lower_swept_command(next)?));
                    }
                }
                Rule::sweep_csv => {
                    csv = Some(self.lower_string(child(&mut super::parts(part), "grammar: to has a file")));
                }
                Rule::sweep_plot => plot = Some(self.lower_sweep_plot(part)),
                _ => return Err(self.internal(&part)),
            }
        }
        let command = command.expect("grammar: a sweep runs a command");
        Ok(Sweep { parameter, from, to, steps, command, then, csv, plot })
    }

    /// One command of `swept`, with its own span.
    fn lower_swept_command(&self, pair: Pair<'_, Rule>) -> Lowered<Command> {
        let span = self.span(&pair);
        Ok(Command { kind: self.lower_command(pair)?, span })
    }

    /// `sweep_plot`: `plot a, b [vs P] [to "FILE"]`.
    fn lower_sweep_plot(&self, pair: Pair<'_, Rule>) -> SweepPlot {
        let mut plot = SweepPlot { columns: Vec::new(), against: None, to: None };
        let mut after_vs = false;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::kw_vs => after_vs = true,
                Rule::ident if after_vs => plot.against = Some(self.lower_ident(&part)),
                Rule::ident => plot.columns.push(self.lower_ident(&part)),
                Rule::plot_file => plot.to = Some(self.lower_plot_file(part)),
                _ => {}
            }
        }
        plot
    }
}
