//! The CLI's training log: one row per iteration, its CSV schema in one place (the page test
//! and the book read `www/assets/walker-train-seed*.csv`, written with it).

use crate::rl::agent::IterationReport;
use crate::walker::walk_test::Evaluation;

/// The log's columns, in order.
pub const COLUMNS: [&str; 14] = [
    "iteration",
    "wall_s",
    "cpu_s",
    "total_steps",
    "mean_return",
    "mean_length",
    "episodes",
    "kl",
    "backtracks",
    "accepted",
    "entropy",
    "vf_ev",
    "eval_distance",
    "eval_falls",
];

/// One iteration of a training run as the log records it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainRow {
    /// 1 for the first iteration.
    pub iteration: usize,
    /// Wall-clock seconds since training started.
    pub wall_s: f64,
    /// CPU seconds since training started (NaN where unknown).
    pub cpu_s: f64,
    /// Steps collected so far.
    pub total_steps: usize,
    /// Mean return of the batch's finished episodes.
    pub mean_return: f64,
    /// Mean length of those episodes, control steps.
    pub mean_length: f64,
    /// Episodes finished in the batch.
    pub episodes: usize,
    /// Mean KL of the policy step, nats.
    pub kl: f64,
    /// Line-search backtracks.
    pub backtracks: usize,
    /// Whether the policy step was kept.
    pub accepted: bool,
    /// Policy entropy, nats.
    pub entropy: f64,
    /// Explained variance of the value function before its fit (NaN without one).
    pub vf_ev: f64,
    /// Mean distance (m) and falls of the walk test, if it ran this iteration.
    pub eval: Option<(f64, usize)>,
}

impl TrainRow {
    /// The row of report `r`, taken `wall_s` and `cpu_s` after training started, with the walk
    /// test's evaluation if one ran.
    pub fn new(r: &IterationReport, wall_s: f64, cpu_s: f64, eval: Option<&Evaluation>) -> Self {
        TrainRow {
            iteration: r.iteration,
            wall_s,
            cpu_s,
            total_steps: r.total_steps,
            mean_return: r.mean_return,
            mean_length: r.mean_length,
            episodes: r.episodes,
            kl: r.trpo.kl,
            backtracks: r.trpo.backtracks,
            accepted: r.trpo.accepted,
            entropy: r.trpo.entropy,
            vf_ev: r
                .value
                .as_ref()
                .map_or(f64::NAN, |v| v.explained_variance_before),
            eval: eval.map(|e| (e.mean_distance, e.falls)),
        }
    }

    /// The header line (no newline).
    pub fn header() -> String {
        COLUMNS.join(",")
    }

    /// The evaluation's distance and falls as the log writes them: NaN and −1 when none ran.
    pub fn eval_columns(&self) -> (f64, i64) {
        self.eval.map_or((f64::NAN, -1), |(d, f)| (d, f as i64))
    }

    /// The row as a CSV line (no newline): times to the millisecond, every other number in
    /// full (Rust's shortest round-trip form).
    pub fn csv(&self) -> String {
        let (d, f) = self.eval_columns();
        format!(
            "{},{:.3},{:.3},{},{},{},{},{},{},{},{},{},{d},{f}",
            self.iteration,
            self.wall_s,
            self.cpu_s,
            self.total_steps,
            self.mean_return,
            self.mean_length,
            self.episodes,
            self.kl,
            self.backtracks,
            self.accepted,
            self.entropy,
            self.vf_ev
        )
    }
}

/// The numbers of column `name` of a log's CSV `text`, first `rows` rows: what a page test or a
/// native test compares a rerun with. Refuses a text without that column or with a cell that
/// is not a number.
pub fn read_column(text: &str, name: &str, rows: usize) -> Result<Vec<f64>, String> {
    let mut lines = text.lines();
    let header = lines.next().ok_or("an empty log")?;
    let at = header
        .split(',')
        .position(|c| c == name)
        .ok_or_else(|| format!("the log has no column {name:?}"))?;
    lines
        .take(rows)
        .map(|l| {
            let cell = l.split(',').nth(at).unwrap_or_default();
            cell.parse()
                .map_err(|_| format!("{name} {cell:?} is not a number"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_column_reads_back_as_written() {
        let text = format!(
            "{}\n{}\n{}\n",
            TrainRow::header(),
            row(None).csv(),
            row(Some((3.0, 1))).csv()
        );
        assert_eq!(
            read_column(&text, "mean_return", 5).unwrap(),
            [14.350755468135018; 2]
        );
        assert_eq!(read_column(&text, "eval_falls", 1).unwrap(), [-1.0]);
        assert!(
            read_column(&text, "speed", 1)
                .unwrap_err()
                .contains("no column")
        );
        assert!(
            read_column(&text, "accepted", 1)
                .unwrap_err()
                .contains("not a number")
        );
        assert!(read_column("", "kl", 1).is_err());
    }

    fn row(eval: Option<(f64, usize)>) -> TrainRow {
        TrainRow {
            iteration: 2,
            wall_s: 0.5584,
            cpu_s: 0.55,
            total_steps: 10_000,
            mean_return: 14.350755468135018,
            mean_length: 17.123711340206185,
            episodes: 291,
            kl: 0.016991635493959073,
            backtracks: 0,
            accepted: true,
            entropy: 5.460815523655936,
            vf_ev: 0.23780318169512582,
            eval,
        }
    }

    #[test]
    fn a_row_is_written_as_the_shipped_logs_are() {
        // Row 2 of the seed-1 record shipped before the walk test (www/assets/), byte for byte.
        assert_eq!(
            row(None).csv(),
            "2,0.558,0.550,10000,14.350755468135018,17.123711340206185,291,0.016991635493959073,0,true,5.460815523655936,0.23780318169512582,NaN,-1"
        );
        assert!(row(Some((12.5, 0))).csv().ends_with(",12.5,0"));
        let cells = row(None).csv().split(',').count();
        assert_eq!(cells, COLUMNS.len());
    }

    #[test]
    fn the_header_names_every_column_once() {
        assert_eq!(
            TrainRow::header(),
            "iteration,wall_s,cpu_s,total_steps,mean_return,mean_length,episodes,kl,backtracks,accepted,entropy,vf_ev,eval_distance,eval_falls"
        );
    }
}
