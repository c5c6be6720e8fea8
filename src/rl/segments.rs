//! A batch as a fixed list of segments, so that any number of workers can collect it and the
//! batch comes out the same bits.
//!
//! Segment k of an iteration starts from a fresh episode drawn from its own seed and runs a
//! fixed number of steps ([`SegmentSpec`]); episodes follow one another inside it, and the last
//! one is cut where the segment ends. What a segment collects depends on its spec, the policy
//! and the observation statistics alone, never on which worker or thread ran it, or what that
//! worker ran before (every episode starts from `Env::reset`). The learner joins the segments in
//! index order ([`join`]): each cut becomes a truncation bootstrapped from V of the cut
//! observation.
//!
//! One batch of S segments is not the same batch as one stream of the same length: S episodes
//! start where the stream had one, and S − 1 more are cut. [`crate::rl::agent::TrainConfig`]'s
//! `segments` of 1 keeps the stream (and every record made before segments existed).

use crate::envs::Env;
use crate::rl::policy::GaussianPolicy;
use crate::rl::rollout::{self, Batch, BatchSize, Experience, RawEnd, RunningNorm};
use crate::rl::value::ValueFunction;
use crate::rng::seeded;
use serde::{Deserialize, Serialize};

/// Where one segment of a batch starts and how long it runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SegmentSpec {
    /// Its place in the batch (0-based); segments are joined in this order.
    pub index: usize,
    /// Seeds every episode start and every action's noise in the segment.
    pub seed: u64,
    /// Steps it collects.
    pub steps: usize,
}

/// The `count` segments of a batch of `total` steps: lengths as equal as possible (the first
/// `total % count` one step longer), seeds spread from `batch_seed`.
pub fn plan(batch_seed: u64, total: usize, count: usize) -> Vec<SegmentSpec> {
    let count = count.clamp(1, total.max(1));
    (0..count)
        .map(|index| SegmentSpec {
            index,
            // Consecutive multiples of an odd constant: distinct seeds for every index.
            seed: batch_seed.wrapping_add((index as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)),
            steps: total / count + usize::from(index < total % count),
        })
        .collect()
}

/// Collects one segment with `env` (whatever it ran before).
pub fn collect_one<E: Env>(
    env: &mut E,
    policy: &GaussianPolicy,
    norm: Option<&RunningNorm>,
    spec: &SegmentSpec,
) -> Experience {
    rollout::run(
        env,
        policy,
        norm,
        BatchSize::Steps(spec.steps),
        &mut seeded(spec.seed),
    )
}

/// The specs worker `worker` of `workers` collects: indices worker, worker + workers, … (the
/// learner, worker 0, always has segment 0).
pub fn share(specs: &[SegmentSpec], worker: usize, workers: usize) -> Vec<SegmentSpec> {
    let workers = workers.max(1);
    specs
        .iter()
        .filter(|s| s.index % workers == worker)
        .copied()
        .collect()
}

/// Collects every spec, the environments sharing them out as [`share`] does: natively one
/// thread per environment, in wasm one after another. Returns `(index, experience)` pairs in
/// index order.
pub fn collect_all<E: Env>(
    envs: &mut [&mut E],
    policy: &GaussianPolicy,
    norm: Option<&RunningNorm>,
    specs: &[SegmentSpec],
) -> Vec<(usize, Experience)> {
    let workers = envs.len().max(1);
    let run = |env: &mut E, mine: Vec<SegmentSpec>| -> Vec<(usize, Experience)> {
        mine.iter()
            .map(|s| (s.index, collect_one(env, policy, norm, s)))
            .collect()
    };
    let mut out: Vec<(usize, Experience)> = if workers == 1 || cfg!(target_arch = "wasm32") {
        envs.iter_mut()
            .take(1)
            .flat_map(|env| run(env, specs.to_vec()))
            .collect()
    } else {
        std::thread::scope(|scope| {
            let handles: Vec<_> = envs
                .iter_mut()
                .enumerate()
                .map(|(w, env)| {
                    let mine = share(specs, w, workers);
                    scope.spawn(move || run(env, mine))
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("a collecting thread panicked"))
                .collect()
        })
    };
    out.sort_by_key(|(i, _)| *i);
    out
}

/// Checks that `parts` are exactly the segments of `specs` (each index once, each its length)
/// and puts them in index order.
pub fn check(
    specs: &[SegmentSpec],
    mut parts: Vec<(usize, Experience)>,
) -> Result<Vec<Experience>, String> {
    parts.sort_by_key(|(i, _)| *i);
    if parts.len() != specs.len() {
        return Err(format!(
            "{} segments arrived for a batch of {}",
            parts.len(),
            specs.len()
        ));
    }
    parts
        .into_iter()
        .zip(specs)
        .map(|((i, e), s)| {
            if i != s.index || e.n != s.steps {
                Err(format!(
                    "segment {i} has {} steps where segment {} should have {}",
                    e.n, s.index, s.steps
                ))
            } else {
                Ok(e)
            }
        })
        .collect()
}

/// Joins segments, in the order given, into one batch: each segment's cut becomes a
/// truncation bootstrapped from V of its cut observation (0 without V).
pub fn join(parts: Vec<Experience>, value: Option<&ValueFunction>) -> Batch {
    let mut all: Option<Experience> = None;
    for mut part in parts {
        let dim = part.obs_dim.max(1);
        if let Some(cut) = part.cut.take() {
            part.finals.extend(cut);
            if let Some(last) = part.ends.last_mut() {
                *last = RawEnd::Truncated(part.finals.len() / dim - 1);
            }
        }
        let Some(acc) = all.as_mut() else {
            all = Some(part);
            continue;
        };
        let offset = acc.finals.len() / dim;
        acc.n += part.n;
        acc.obs.extend(part.obs);
        acc.raw_obs.extend(part.raw_obs);
        acc.actions.extend(part.actions);
        acc.rewards.extend(part.rewards);
        acc.timesteps.extend(part.timesteps);
        acc.ends.extend(part.ends.into_iter().map(|e| match e {
            RawEnd::Truncated(i) => RawEnd::Truncated(i + offset),
            other => other,
        }));
        acc.finals.extend(part.finals);
        acc.episode_returns.extend(part.episode_returns);
        acc.episode_lengths.extend(part.episode_lengths);
    }
    all.expect("a batch has at least one segment")
        .into_batch(value)
}

/// How [`encode`] writes a step's end: 0 goes on, 1 terminated, 2 + i truncated with final i.
fn end_code(e: &RawEnd) -> f64 {
    match e {
        RawEnd::Continues => 0.0,
        RawEnd::Terminated => 1.0,
        RawEnd::Truncated(i) => 2.0 + *i as f64,
    }
}

/// Collected segments as one flat array of numbers, to post between Web Workers without JSON:
/// a count, then per segment its length and its fields. Counts and indices are written as
/// `f64`, exact below 2⁵³.
pub fn encode(parts: &[(usize, Experience)]) -> Vec<f64> {
    let mut out = vec![parts.len() as f64];
    for (index, e) in parts {
        let mut f = vec![
            *index as f64,
            e.n as f64,
            e.obs_dim as f64,
            e.act_dim as f64,
            e.finals.len() as f64,
            e.episode_returns.len() as f64,
            e.cut.as_ref().map_or(-1.0, |c| c.len() as f64),
        ];
        f.extend(&e.obs);
        f.extend(&e.raw_obs);
        f.extend(&e.actions);
        f.extend(&e.rewards);
        f.extend(e.timesteps.iter().map(|&t| t as f64));
        f.extend(e.ends.iter().map(end_code));
        f.extend(&e.finals);
        f.extend(e.cut.iter().flatten());
        f.extend(&e.episode_returns);
        f.extend(e.episode_lengths.iter().map(|&l| l as f64));
        out.push(f.len() as f64);
        out.extend(f);
    }
    out
}

/// Reads what [`encode`] wrote; a malformed array is refused with the reason.
pub fn decode(data: &[f64]) -> Result<Vec<(usize, Experience)>, String> {
    let mut r = Reader { data, at: 0 };
    let count = r.count()?;
    let mut parts = Vec::with_capacity(count.min(1024));
    for _ in 0..count {
        let len = r.count()?;
        let end = r.at + len;
        let index = r.count()?;
        let n = r.count()?;
        let obs_dim = r.count()?;
        let act_dim = r.count()?;
        let finals = r.count()?;
        let episodes = r.count()?;
        let cut = r.take(1)?[0];
        let obs = r.take(n * obs_dim)?.to_vec();
        let raw_obs = r.take(n * obs_dim)?.to_vec();
        let actions = r.take(n * act_dim)?.to_vec();
        let rewards = r.take(n)?.to_vec();
        let timesteps = r.counts(n)?;
        let ends = r
            .counts(n)?
            .into_iter()
            .map(|c| match c {
                0 => Ok(RawEnd::Continues),
                1 => Ok(RawEnd::Terminated),
                c if (c - 2) * obs_dim < finals => Ok(RawEnd::Truncated(c - 2)),
                c => Err(format!(
                    "segment {index}: step end {c} names no final state"
                )),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let final_obs = r.take(finals)?.to_vec();
        let cut = if cut < 0.0 {
            None
        } else {
            Some(r.take(cut as usize)?.to_vec())
        };
        let episode_returns = r.take(episodes)?.to_vec();
        let episode_lengths = r.counts(episodes)?;
        if r.at != end {
            return Err(format!(
                "segment {index}: its length does not match its fields"
            ));
        }
        parts.push((
            index,
            Experience {
                obs_dim,
                act_dim,
                n,
                obs,
                raw_obs,
                actions,
                rewards,
                ends,
                timesteps,
                finals: final_obs,
                cut,
                episode_returns,
                episode_lengths,
            },
        ));
    }
    if r.at != data.len() {
        return Err("numbers left over after the last segment".into());
    }
    Ok(parts)
}

struct Reader<'a> {
    data: &'a [f64],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, k: usize) -> Result<&[f64], String> {
        let end = self.at.checked_add(k).filter(|&e| e <= self.data.len());
        let end = end.ok_or("the segment data ends early")?;
        let s = &self.data[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn counts(&mut self, k: usize) -> Result<Vec<usize>, String> {
        self.take(k)?
            .iter()
            .map(|&x| {
                if x >= 0.0 && x.fract() == 0.0 && x < 9.0e15 {
                    Ok(x as usize)
                } else {
                    Err(format!("{x} is not a count"))
                }
            })
            .collect()
    }

    fn count(&mut self) -> Result<usize, String> {
        Ok(self.counts(1)?[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::cartpole::CartPole;

    fn policy() -> GaussianPolicy {
        GaussianPolicy::new(4, &[8], 1, 0.0, &mut seeded(3))
    }

    fn value() -> ValueFunction {
        ValueFunction::new(4, &[8], &mut seeded(4))
    }

    fn specs() -> Vec<SegmentSpec> {
        plan(77, 403, 5)
    }

    #[test]
    fn the_plan_covers_the_batch_with_near_equal_distinct_segments() {
        let s = specs();
        assert_eq!(
            s.iter().map(|s| s.steps).collect::<Vec<_>>(),
            [81, 81, 81, 80, 80]
        );
        assert_eq!(s.iter().map(|s| s.steps).sum::<usize>(), 403);
        let mut seeds: Vec<u64> = s.iter().map(|s| s.seed).collect();
        seeds.dedup();
        assert_eq!(seeds.len(), 5);
        assert_eq!(plan(77, 403, 5), s, "a pure function of its arguments");
        assert_eq!(plan(1, 3, 10).len(), 3, "never a segment of no steps");
    }

    #[test]
    fn a_batch_is_the_same_bits_for_one_two_or_three_workers() {
        let (p, v) = (policy(), value());
        let norm = {
            let mut n = RunningNorm::new(4);
            n.update(&[0.1, -0.2, 0.03, 0.5, -0.3, 0.2, -0.01, 0.1], 2);
            n
        };
        let batches: Vec<Batch> = (1..=3)
            .map(|workers| {
                let mut envs: Vec<CartPole> = (0..workers).map(|_| CartPole::default()).collect();
                let mut envs: Vec<&mut CartPole> = envs.iter_mut().collect();
                let parts = collect_all(&mut envs, &p, Some(&norm), &specs());
                join(check(&specs(), parts).unwrap(), Some(&v))
            })
            .collect();
        assert_eq!(batches[0], batches[1]);
        assert_eq!(batches[0], batches[2]);
        assert_eq!(batches[0].n, 403);
    }

    #[test]
    fn a_segment_does_not_depend_on_what_its_environment_ran_before() {
        let p = policy();
        let s = specs();
        let mut used = CartPole::default();
        let _ = collect_one(&mut used, &p, None, &s[0]);
        let after = collect_one(&mut used, &p, None, &s[3]);
        let fresh = collect_one(&mut CartPole::default(), &p, None, &s[3]);
        assert_eq!(after, fresh);
    }

    #[test]
    fn joined_cuts_bootstrap_from_the_value_of_the_cut_observation() {
        use crate::estimators::gae::StepEnd;
        let (p, v) = (policy(), value());
        let s = specs();
        let parts: Vec<Experience> = s
            .iter()
            .map(|s| collect_one(&mut CartPole::default(), &p, None, s))
            .collect();
        let b = join(parts.clone(), Some(&v));
        let mut at = 0;
        for part in &parts {
            at += part.n;
            let expect = match &part.cut {
                Some(o) => StepEnd::Truncated {
                    next_value: v.predict(o, 1)[0],
                },
                None => b.ends[at - 1],
            };
            assert_eq!(b.ends[at - 1], expect);
            // The next segment starts a new episode.
            if at < b.n {
                assert_eq!(b.timesteps[at], 0);
            }
        }
        assert_eq!(b.last_value, 0.0);
        let episodes: usize = parts.iter().map(|p| p.episode_lengths.len()).sum();
        assert_eq!(b.episode_lengths.len(), episodes);
    }

    #[test]
    fn one_segment_joined_is_the_stream_batch_with_its_cut_as_a_truncation() {
        use crate::estimators::gae::StepEnd;
        let (p, v) = (policy(), value());
        let spec = SegmentSpec {
            index: 0,
            seed: 9,
            steps: 150,
        };
        let stream = rollout::collect(
            &mut CartPole::default(),
            &p,
            Some(&v),
            None,
            BatchSize::Steps(150),
            &mut seeded(9),
        );
        let joined = join(
            vec![collect_one(&mut CartPole::default(), &p, None, &spec)],
            Some(&v),
        );
        assert_eq!(joined.obs, stream.obs);
        assert_eq!(joined.rewards, stream.rewards);
        let n = stream.n;
        assert_eq!(joined.ends[..n - 1], stream.ends[..n - 1]);
        if stream.ends[n - 1] == StepEnd::Continues {
            assert_eq!(
                joined.ends[n - 1],
                StepEnd::Truncated {
                    next_value: stream.last_value
                }
            );
        }
    }

    #[test]
    fn encoded_segments_decode_to_the_same_experience() {
        let p = policy();
        let parts: Vec<(usize, Experience)> = specs()
            .iter()
            .map(|s| (s.index, collect_one(&mut CartPole::default(), &p, None, s)))
            .collect();
        let flat = encode(&parts);
        assert_eq!(decode(&flat).unwrap(), parts);
        // Cut anywhere, or with a number changed into a non-count, it is refused.
        assert!(decode(&flat[..flat.len() - 1]).is_err());
        let mut bad = flat.clone();
        bad[2] = 0.5; // the first segment's index
        assert!(decode(&bad).is_err());
        assert!(decode(&[]).is_err());
        let mut longer = flat.clone();
        longer.push(0.0);
        assert!(decode(&longer).is_err());
    }

    #[test]
    fn a_missing_or_wrong_segment_is_refused() {
        let p = policy();
        let s = specs();
        let mut parts: Vec<(usize, Experience)> = s
            .iter()
            .map(|s| (s.index, collect_one(&mut CartPole::default(), &p, None, s)))
            .collect();
        assert!(check(&s, parts.clone()).is_ok());
        let last = parts.pop().unwrap();
        assert!(check(&s, parts.clone()).unwrap_err().contains("4 segments"));
        parts.push((0, last.1));
        assert!(check(&s, parts).is_err());
    }
}
