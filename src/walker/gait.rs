//! Gait measures of one episode: speed, mean torso tilt, and whether the feet touch down in
//! turn (left, right, left…), which is what tells a walk from a hop or a shuffle.

use serde::Serialize;

/// Running gait measures, updated once per control step.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GaitStats {
    /// Simulated time measured, s.
    pub time: f64,
    /// Torso distance covered, m.
    pub distance: f64,
    /// Mean forward speed, m/s.
    pub speed: f64,
    /// Mean absolute torso tilt from upright, degrees.
    pub mean_tilt_deg: f64,
    /// Touch-downs (a foot's contact starting) counted.
    pub touchdowns: usize,
    /// Of consecutive touch-downs, the fraction made by the other foot than the one before
    /// (1 = strictly alternating steps; 0 = one foot only, or both feet together).
    pub alternation: f64,
    #[serde(skip)]
    tilt_sum: f64,
    #[serde(skip)]
    steps: usize,
    #[serde(skip)]
    last_contacts: [bool; 2],
    #[serde(skip)]
    last_foot: Option<usize>,
    #[serde(skip)]
    alternating: usize,
}

impl GaitStats {
    /// Records one control step of `dt` seconds: torso distance from the start (m), torso
    /// tilt (rad) and the feet's ground contacts (left, right).
    pub fn record(&mut self, dt: f64, distance: f64, tilt: f64, contacts: [bool; 2]) {
        self.steps += 1;
        self.time += dt;
        self.distance = distance;
        self.speed = distance / self.time;
        self.tilt_sum += tilt.abs();
        self.mean_tilt_deg = (self.tilt_sum / self.steps as f64).to_degrees();
        let down: Vec<usize> = (0..2)
            .filter(|&f| contacts[f] && !self.last_contacts[f])
            .collect();
        // A step on both feet at once is not an alternation: it counts as a repeat.
        for &f in &down {
            if let Some(prev) = self.last_foot {
                self.touchdowns_between(prev != f && down.len() == 1);
            } else {
                self.touchdowns += 1;
            }
            self.last_foot = Some(f);
        }
        self.last_contacts = contacts;
    }

    fn touchdowns_between(&mut self, alternated: bool) {
        self.touchdowns += 1;
        if alternated {
            self.alternating += 1;
        }
        self.alternation = self.alternating as f64 / (self.touchdowns - 1) as f64;
    }
}
