//! The `hugbench` command line: the clap command tree, common flags, and the entry point
//! shared by `main.rs` and tests.
//!
//! Exit codes: 0 success; 1 a command failed (bad data, I/O, ...); 2 bad usage (clap)
//! or a command whose experiment is not built yet. Every failure prints exactly one
//! line to stderr: `hugbench <command>: <what went wrong, naming file/field>`.

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::commands::{self, NotBuilt};
use crate::error::Result;
use crate::progress::Bar;

/// Seed used when `--seed` is not given.
pub const DEFAULT_SEED: u64 = 2020;

/// hugbench: simulated whole-body human-robot hugging with Bayesian Interaction
/// Primitives (after Campbell & Yamane, ICRA 2020).
#[derive(Debug, Parser)]
#[command(
    name = "hugbench",
    version,
    propagate_version = true,
    arg_required_else_help = true
)]
pub struct Cli {
    /// Flags accepted by every command.
    #[command(flatten)]
    pub common: Common,
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Flags shared by every command (accepted before or after the command name).
#[derive(Debug, Clone, Default, Args)]
pub struct Common {
    /// Master seed; every random stream is derived from it [default: 2020]
    #[arg(long, global = true, value_name = "N")]
    pub seed: Option<u64>,
    /// Worker threads [default: available cores]; results do not depend on it
    #[arg(long, global = true, value_name = "N",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    pub jobs: Option<usize>,
    /// No progress bars or summaries (errors are still printed)
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// TOML configuration file whose tables mirror the config structs
    #[arg(long, global = true, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

impl Common {
    /// `--seed`, or [`DEFAULT_SEED`].
    pub fn seed(&self) -> u64 {
        self.seed.unwrap_or(DEFAULT_SEED)
    }

    /// A local thread pool of `--jobs` threads.
    pub fn pool(&self) -> Result<rayon::ThreadPool> {
        crate::jobs::pool(self.jobs)
    }

    /// A progress bar for `what`, hidden with `--quiet` or when stderr is not a terminal.
    pub fn progress(&self, what: &str) -> Bar {
        Bar::new(what, self.quiet)
    }

    /// The whole `--config` file as a TOML table (empty without `--config`).
    pub fn config_table(&self) -> Result<toml::Table> {
        match &self.config {
            Some(p) => crate::io::read_toml(p),
            None => Ok(toml::Table::new()),
        }
    }

    /// Table `section` of the `--config` file deserialized as `T` (unknown keys are
    /// errors when `T` denies them); `T::default()` when absent or without `--config`.
    /// The file's table is merged onto `T::default()` first, so a nested table (e.g.
    /// `[online.bip]`) keeps the section's defaults for the keys it does not set
    /// rather than falling back to the nested type's own defaults (bip's generic R
    /// floor 1e-4 instead of the hug protocols' 1e4, say).
    pub fn config_section<T: DeserializeOwned + Serialize + Default>(
        &self,
        section: &str,
    ) -> Result<T> {
        let Some(path) = &self.config else {
            return Ok(T::default());
        };
        let mut table = self.config_table()?;
        let bad =
            |e: String| crate::Error::invalid(path, format!("[{section}]"), e.replace('\n', " "));
        match table.remove(section) {
            None => Ok(T::default()),
            Some(v) => {
                let mut merged =
                    toml::Value::try_from(T::default()).map_err(|e| bad(e.to_string()))?;
                merge_toml(&mut merged, v);
                merged
                    .try_into()
                    .map_err(|e: toml::de::Error| bad(e.to_string()))
            }
        }
    }

    /// Prints a one-line summary to stdout unless `--quiet`.
    pub fn say(&self, line: &str) {
        if !self.quiet {
            println!("{line}");
        }
    }
}

/// Overlays `over` on `base`: tables merge key by key (recursively), any other value
/// (arrays included) replaces the base's.
fn merge_toml(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(x) => merge_toml(x, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// Every command of DESIGN.md §9.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Press a probe on every pad with known forces; writes sensors.json, sensors.md
    Sensors(commands::sensors::Args),
    /// Synthetic partner populations
    Partners(commands::partners::Args),
    /// Generate demonstrations; writes a dataset directory with manifest.json
    Generate(commands::generate::Args),
    /// Offline cross-validation (paper Table I); writes table1.json, table1.md, plots
    Table1(commands::table1::Args),
    /// Closed-loop hugs and edge cases; writes online.json, online.md, plots
    Online(commands::online::Args),
    /// Parameter sweep over a grid, shardable across machines
    Sweep(commands::sweep::Args),
    /// Merge sweep shard directories into sweep.json and sweep.csv
    Merge(commands::merge::Args),
    /// Everything above in one run; writes report.md
    Reproduce(commands::reproduce::Args),
    /// Measured speed figures; writes perf.json
    Perf(commands::perf::Args),
    /// Render a recorded episode to images
    Render(commands::render::Args),
}

impl Command {
    /// The command's name as typed.
    pub fn name(&self) -> &'static str {
        match self {
            Command::Sensors(_) => "sensors",
            Command::Partners(_) => "partners",
            Command::Generate(_) => "generate",
            Command::Table1(_) => "table1",
            Command::Online(_) => "online",
            Command::Sweep(_) => "sweep",
            Command::Merge(_) => "merge",
            Command::Reproduce(_) => "reproduce",
            Command::Perf(_) => "perf",
            Command::Render(_) => "render",
        }
    }
}

/// Runs a parsed command line.
pub fn dispatch(cli: &Cli) -> anyhow::Result<()> {
    let c = &cli.common;
    // A broken config file is reported up front, whatever the command reads from it.
    c.config_table()?;
    match &cli.command {
        Command::Sensors(a) => commands::sensors::run(a, c),
        Command::Partners(a) => commands::partners::run(a, c),
        Command::Generate(a) => commands::generate::run(a, c),
        Command::Table1(a) => commands::table1::run(a, c),
        Command::Online(a) => commands::online::run(a, c),
        Command::Sweep(a) => commands::sweep::run(a, c),
        Command::Merge(a) => commands::merge::run(a, c),
        Command::Reproduce(a) => commands::reproduce::run(a, c),
        Command::Perf(a) => commands::perf::run(a, c),
        Command::Render(a) => commands::render::run(a, c),
    }
}

/// Exit status for a failed command: 2 for [`NotBuilt`], 1 otherwise.
pub fn exit_code(err: &anyhow::Error) -> u8 {
    if err.downcast_ref::<NotBuilt>().is_some() {
        2
    } else {
        1
    }
}

/// The single stderr line for a failed `command`: the error chain joined by ": ",
/// skipping causes whose text an outer message already includes (many error types
/// print their source inside their own message).
pub fn error_line(command: &str, err: &anyhow::Error) -> String {
    let mut line = format!("hugbench {command}");
    for cause in err.chain() {
        let text = cause.to_string();
        if !text.is_empty() && !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line.replace(['\n', '\r'], " ")
}

/// Parses `args` (including the program name), runs the command, prints any error as
/// one line to stderr, and returns the exit status. `main` is this function.
pub fn main_with<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            let code = ExitCode::from(e.exit_code().clamp(0, 255) as u8);
            match e.kind() {
                ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    let _ = e.print();
                }
                _ => eprintln!("{}", usage_error_line(&e)),
            }
            return code;
        }
    };
    match dispatch(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", error_line(cli.command.name(), &e));
            ExitCode::from(exit_code(&e))
        }
    }
}

/// clap's usage error as one line: `hugbench: <reason> (see --help)`.
pub fn usage_error_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let first = text.lines().next().unwrap_or("invalid arguments");
    let reason = first.strip_prefix("error: ").unwrap_or(first);
    format!("hugbench: {reason} (see --help)")
}

/// Parses and runs `args` without printing: for tests that drive the CLI in-process.
pub fn run_args<I, T>(args: I) -> anyhow::Result<()>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = Cli::try_parse_from(args)?;
    dispatch(&cli)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn command_tree_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn common_flags_work_before_and_after_the_command() {
        let a = Cli::try_parse_from([
            "hugbench", "--seed", "3", "perf", "--out", "o", "--jobs", "2", "-q",
        ])
        .unwrap();
        assert_eq!(
            (a.common.seed(), a.common.jobs, a.common.quiet),
            (3, Some(2), true)
        );
        let b = Cli::try_parse_from(["hugbench", "perf", "--out", "o"]).unwrap();
        assert_eq!((b.common.seed(), b.common.jobs), (DEFAULT_SEED, None));
        assert!(Cli::try_parse_from(["hugbench", "perf", "--out", "o", "--jobs", "0"]).is_err());
    }

    #[test]
    fn placeholders_exit_2_and_failures_exit_1_with_one_line() {
        let e = crate::commands::not_built("the experiment is missing");
        assert_eq!(exit_code(&e), 2);
        assert_eq!(
            error_line("online", &e),
            "hugbench online: not built yet (the experiment is missing)"
        );
        let e = anyhow::Error::from(crate::Error::invalid(
            "d/manifest.json",
            "version",
            "unsupported\nversion",
        ))
        .context("loading dataset");
        assert_eq!(exit_code(&e), 1);
        assert_eq!(
            error_line("table1", &e),
            "hugbench table1: loading dataset: d/manifest.json: version: unsupported version"
        );
    }

    #[test]
    fn error_line_does_not_repeat_a_source_already_in_the_message() {
        #[derive(Debug, thiserror::Error)]
        #[error("{path}: {source}")]
        struct Wrapped {
            path: String,
            source: std::io::Error,
        }
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file");
        let e = anyhow::Error::from(Wrapped {
            path: "e.jsonl".into(),
            source: io,
        })
        .context("loading episode");
        assert_eq!(
            error_line("render", &e),
            "hugbench render: loading episode: e.jsonl: No such file"
        );
    }

    #[test]
    fn config_sections_deserialize_strictly() {
        #[derive(Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
        #[serde(deny_unknown_fields)]
        struct Gen {
            demos: u32,
        }
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.toml");
        std::fs::write(&p, "[generate]\ndemos = 5\n[other]\nx = 1\n").unwrap();
        let c = Common {
            config: Some(p.clone()),
            ..Common::default()
        };
        assert_eq!(
            c.config_section::<Gen>("generate").unwrap(),
            Gen { demos: 5 }
        );
        assert_eq!(c.config_section::<Gen>("absent").unwrap(), Gen::default());
        let e = c.config_section::<Gen>("other").unwrap_err().to_string();
        assert!(e.contains("c.toml: [other]") && e.contains('x'), "{e}");
        assert!(!e.contains('\n'));
    }

    /// A nested table keeps the enclosing section's defaults for the keys it leaves out
    /// (here `[online.bip]`: the online filter's process noise and the hug protocols' R
    /// floor, not bip's generic ones), and an unknown nested key is still an error.
    #[test]
    fn nested_config_tables_keep_the_sections_defaults() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.toml");
        std::fs::write(
            &p,
            "[online.bip]\nmonotone_phase = true\n[table1.bip]\nbasis_count = 12\n[bad.bip]\nnope = 1\n",
        )
        .unwrap();
        let c = Common {
            config: Some(p.clone()),
            ..Common::default()
        };
        let online: crate::online::OnlineConfig = c.config_section("online").unwrap();
        let d = crate::online::OnlineConfig::default();
        assert!(online.bip.monotone_phase);
        assert_eq!(online.bip.process_noise, d.bip.process_noise);
        assert_eq!(online.bip.r_floor, d.bip.r_floor);
        assert_ne!(d.bip.r_floor, bip::BipConfig::default().r_floor);
        assert_eq!(online.lookahead, d.lookahead);
        let t1: crate::offline::Table1Config = c.config_section("table1").unwrap();
        assert_eq!(t1.bip.basis_count, 12);
        assert_eq!(
            t1.bip.r_floor,
            crate::offline::Table1Config::default().bip.r_floor
        );
        let e = c
            .config_section::<crate::online::OnlineConfig>("bad")
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.toml: [bad]"), "{e}");
    }
}
