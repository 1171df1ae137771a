//! The flags of the run parameters, made from [`PARAMS`]: one flag per parameter, named after it with
//! dashes, its help the field's documentation, its default the paper's value, its text read as the
//! config key's value is. clap's derive cannot see the declaration, so [`RunFlags`] implements clap's
//! traits by hand from it.

use clap::{Arg, ArgMatches, Command, FromArgMatches};

use rgoal::run::{PARAMS, Param, RawValue, RunConfig};

/// A [`RunConfig`] as the flags of `rgoal run` set it (not yet validated).
#[derive(Clone, Debug)]
pub(super) struct RunFlags(pub RunConfig);

/// A string made once per process and kept for its life (clap's builder takes `'static` text).
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// The flag of parameter `p`.
fn arg(p: &'static Param) -> Arg {
    let help: Vec<&str> = p.doc.lines().map(str::trim).collect();
    Arg::new(p.name)
        .long(leak(p.flag().trim_start_matches('-').to_string()))
        .value_name(p.value_name)
        .help(leak(help.join(" ")))
        .help_heading(p.group.heading())
        .default_value(leak((p.show)(&RunConfig::default())))
        .allow_negative_numbers(true)
        // Read the text as the config value would be, and check that the parameter takes it (an
        // integer of the right size, a known choice), so that clap refuses a bad one by its flag.
        .value_parser(move |text: &str| -> Result<RawValue, String> {
            let v = (p.parse)(text)?;
            (p.set)(&mut RunConfig::default(), &v)?;
            Ok(v)
        })
}

impl FromArgMatches for RunFlags {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut flags = RunFlags(RunConfig::default());
        flags.update_from_arg_matches(m)?;
        Ok(flags)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        for p in PARAMS {
            if let Some(v) = m.get_one::<RawValue>(p.name) {
                (p.set)(&mut self.0, v).expect("the value parser checked the value");
            }
        }
        Ok(())
    }
}

impl clap::Args for RunFlags {
    fn augment_args(cmd: Command) -> Command {
        PARAMS.iter().fold(cmd, |cmd, p| cmd.arg(arg(p)))
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}
