//! Progress of a long run: a live bar on a terminal, periodic plain lines otherwise.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

pub struct Progress {
    bar: Option<ProgressBar>,
    t_end: f64,
    start: Instant,
    next_line: f64,
    quiet: bool,
}

/// What the display shows after each step.
pub struct StepInfo<'a> {
    pub t: f64,
    pub dt: f64,
    pub limiter: &'a str,
    pub poisson_iterations: usize,
    pub particle_steps: f64,
}

impl Progress {
    pub fn new(name: &str, t_end: f64, quiet: bool) -> Self {
        let bar = if !quiet && std::io::stderr().is_terminal() {
            let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr_with_hz(4));
            b.set_style(
                ProgressStyle::with_template(
                    "{prefix} [{bar:30}] {percent:>3}% {elapsed_precise} ETA {eta_precise} {msg}",
                )
                .expect("static template")
                .progress_chars("=> "),
            );
            b.set_prefix(name.to_string());
            Some(b)
        } else {
            None
        };
        Self {
            bar,
            t_end,
            start: Instant::now(),
            next_line: 0.1,
            quiet,
        }
    }

    pub fn update(&mut self, s: &StepInfo) {
        let frac = (s.t / self.t_end).clamp(0.0, 1.0);
        let wall = self.start.elapsed().as_secs_f64();
        let rate = s.particle_steps / wall.max(1e-9);
        let msg = format!(
            "t={:.4}s dt={:.2e}s ({}) it={} {:.2e} particle-steps/s",
            s.t, s.dt, s.limiter, s.poisson_iterations, rate
        );
        if let Some(b) = &self.bar {
            b.set_position((frac * 1000.0) as u64);
            b.set_message(msg);
        } else if !self.quiet && frac + 1e-12 >= self.next_line {
            let eta = if frac > 0.0 { wall * (1.0 - frac) / frac } else { 0.0 };
            eprintln!("{:>3.0}% wall {:.1}s ETA {:.1}s {}", frac * 100.0, wall, eta, msg);
            self.next_line += 0.1;
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
