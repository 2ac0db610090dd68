//! The `whirl` command line: parse → resolve → run → exit code.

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

/// SIGINT asks the running analysis to stop after its current point (its partial result and
/// summary entry are written, exit 130); a second SIGINT ends the process at once (a later run
/// into the folder removes any temporaries it left).
fn stop_on_sigint() {
    #[cfg(unix)]
    {
        extern "C" fn on_sigint(_: libc::c_int) {
            if whirl::system::interrupt::requested() {
                // SAFETY: _exit is async-signal-safe.
                unsafe { libc::_exit(130) };
            }
            whirl::system::interrupt::request();
        }
        // SAFETY: the handler only touches an atomic flag and calls _exit.
        unsafe {
            libc::signal(
                libc::SIGINT,
                on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t,
            );
        }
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
            let path = out.unwrap_or_else(|| PathBuf::from("output").join(&s.name));
            // An output folder that cannot be made or is in use is bad input: nothing has run.
            let dir = match whirl::study::OutputDir::open(&path) {
                Ok(d) => d,
                Err(e) => {
                    eprintln!("error: {e}");
                    return Ok(ExitCode::from(2));
                }
            };
            stop_on_sigint();
            for note in whirl::study::cost_notes(&s, only.as_deref()) {
                eprintln!("{note}");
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
            let summary = whirl::study::run(&s, &dir, only.as_deref(), &mut bars)?;
            for a in &summary.analyses {
                println!(
                    "{:<16} {:<13} {:<20} {:>8.3} s  {} events",
                    a.name,
                    a.kind,
                    a.status,
                    a.wall_seconds,
                    a.events.len()
                );
                if let Some(e) = &a.error {
                    eprintln!("error: {e}");
                }
            }
            println!("wrote {}", path.display());
            Ok(if summary.interrupted() {
                ExitCode::from(130)
            } else if summary.all_succeeded() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
    }
}
