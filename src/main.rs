//! The `whirl` command line: parse → resolve → run → exit code.

use anyhow::Context;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use whirl::system::Observer;

#[derive(Parser)]
#[command(
    name = "whirl",
    version,
    about = "Nonlinear dynamics of rotating machinery and flexible structures"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a study: every analysis writes NAME.json, NAME.csv, NAME.svg, NAME.png, plus summary.json.
    Run {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder (default: output/<study name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only the analysis with this name.
        #[arg(long)]
        only: Option<String>,
    },
    /// Resolve and validate a study without running it.
    Check {
        /// The study file (TOML).
        study: PathBuf,
    },
    /// Re-render the plots of a saved result DIR/NAME.json without solving.
    Plot {
        /// The result file.
        result: PathBuf,
    },
    /// List model kinds, analysis kinds and nonlinear element kinds.
    List,
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
struct Progress(indicatif::ProgressBar);

impl Observer for Progress {
    fn progress(&mut self, f: f64) {
        self.0.set_position((f * 1000.0) as u64);
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}

fn main() -> ExitCode {
    whirl::linalg::init_single_threaded();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::List => {
            for (group, kind, what) in whirl::study::catalogue() {
                println!("{group:<9} {kind:<18} {what}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { study } => match whirl::study::load(&study) {
            Ok(s) => {
                println!("{}: ok ({} analyses)", study.display(), s.analyses.len());
                Ok(ExitCode::SUCCESS)
            }
            Err(e) => {
                eprintln!("{e}");
                Ok(ExitCode::from(2))
            }
        },
        Command::Plot { result } => match whirl::study::replot(&result) {
            Ok(files) => {
                for f in files {
                    println!("{}", f.display());
                }
                Ok(ExitCode::SUCCESS)
            }
            Err(e) => {
                eprintln!("{e}");
                Ok(ExitCode::from(2))
            }
        },
        Command::Run { study, out, only } => {
            let s = match whirl::study::load(&study) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(ExitCode::from(2));
                }
            };
            if let Some(o) = &only {
                if !s.analyses.iter().any(|a| a.name() == o) {
                    eprintln!("{}: no analysis named `{o}`", study.display());
                    return Ok(ExitCode::from(2));
                }
            }
            let dir = out.unwrap_or_else(|| PathBuf::from("output").join(&s.name));
            // An output folder that cannot be made is bad input: nothing has run yet.
            if let Err(e) = std::fs::create_dir_all(&dir) {
                eprintln!("{}: cannot create the output folder: {e}", dir.display());
                return Ok(ExitCode::from(2));
            }
            let mut bars = |name: &str| -> Box<dyn Observer> {
                let bar = indicatif::ProgressBar::with_draw_target(
                    Some(1000),
                    indicatif::ProgressDrawTarget::stderr(),
                );
                bar.set_style(
                    indicatif::ProgressStyle::with_template("{msg:>12} [{bar:40}] {percent}%")
                        .expect("valid template"),
                );
                bar.set_message(name.to_string());
                Box::new(Progress(bar))
            };
            let summary = whirl::study::run(&s, &dir, only.as_deref(), &mut bars)
                .with_context(|| format!("writing into {}", dir.display()))?;
            for a in &summary.analyses {
                println!(
                    "{:<16} {:<13} {:<20} {:>8.3} s  {} events",
                    a.name,
                    a.kind,
                    a.status,
                    a.wall_seconds,
                    a.events.len()
                );
            }
            println!("wrote {}", dir.display());
            Ok(if summary.all_succeeded() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
    }
}
