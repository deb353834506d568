//! The timing protocol behind every published figure (`docs/method.md` §5).
//!
//! Frame times on a shared machine drift (other processes, frequency
//! changes, a neighbour's cache traffic), so a figure is only as good as the
//! way it was taken. The protocol, after paired benchmarking (tango-bench)
//! and the classic order-statistic interval for a median:
//!
//! 1. **Warm-up**: every subject renders untimed frames for
//!    [`Protocol::warm_up`] (at least two); the warm-up also estimates its
//!    frame time, which fixes how many frames it renders per round so that
//!    each subject's block lasts about [`Protocol::block`].
//! 2. **Rounds**: in each round every subject renders its block, in an order
//!    drawn afresh for every round ([`round_order`]), so that drift hits all
//!    subjects alike and no subject always follows the same one. A subject's
//!    value in a round is the median of its block's frame times.
//! 3. **Ratios within a round**: for each requested pair `(a, b)` the round
//!    gives `t_a / t_b`; the figure is the median of those ratios over the
//!    rounds, with a 95 % **order-statistic interval** (distribution-free:
//!    the ranks come from the binomial(rounds, ½) distribution, see
//!    [`median_interval`]). Times get the same interval over rounds.
//! 4. **Quiet gate**: around each round the CPU time used by *other*
//!    processes is read from `/proc/stat` less this process's own
//!    (`/proc/self/stat`), in cores; a round over [`Protocol::quiet`] is
//!    discarded and redone, and the load seen is recorded.
//! 5. **Stopping rule**: the rule looks after [`Protocol::min_rounds`] kept
//!    rounds and then at counts growing by half ([`is_look`]); rounds stop
//!    at the first look where every watched ratio's interval (or, with no
//!    pairs, every time's) has a half-width of at most [`Protocol::target`]
//!    of its median; or at [`Protocol::max_rounds`] kept rounds or
//!    [`Protocol::max_time`] — then the figure says it was capped. Stopping
//!    on the data makes the 95 % nominal: a simulation in the tests measures
//!    the coverage the rule leaves. With `min_rounds == max_rounds` there is
//!    no stopping rule (a fixed number of rounds).
//!
//! The last frame of every block has its checksum compared (untimed) with
//! the first warm-up frame's, so a subject whose output changes cannot pass
//! as a result; callers compare [`Timing::checksum`] with a verified frame's.

use std::time::{Duration, Instant};

/// Something whose frames are timed: [`frame`](Subject::frame) renders one
/// (timed); [`checksum`](Subject::checksum) identifies it (untimed).
pub trait Subject {
    /// Renders one frame.
    fn frame(&mut self) -> Result<(), String>;
    /// A checksum of the last frame rendered.
    fn checksum(&self) -> u64;
}

/// The protocol's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Protocol {
    /// Untimed frames per subject before the first round (at least two).
    pub warm_up: Duration,
    /// Each subject's share of a round: it renders `⌈block / frame time⌉`
    /// frames (at least one) per round.
    pub block: Duration,
    /// A round lasts at least this long (the blocks grow to reach it), so
    /// that `/proc/stat`'s 10 ms ticks resolve the quiet gate.
    pub min_round: Duration,
    /// Kept rounds before the stopping rule is first applied (6 is the
    /// fewest with a 95 % order-statistic interval; equal to `max_rounds`:
    /// exactly that many rounds, no stopping rule).
    pub min_rounds: usize,
    /// Kept rounds at most.
    pub max_rounds: usize,
    /// Time at most for the whole measurement, warm-up included.
    pub max_time: Duration,
    /// Stop when every interval's half-width is at most this share of its median.
    pub target: f64,
    /// A round during which other processes used more than this many cores
    /// (on average) is redone.
    pub quiet: f64,
}

impl Protocol {
    /// The settings of every published figure: 0.3 s warm-up, blocks of
    /// 15 ms, rounds of at least 0.2 s, 12 to 400 rounds, 3 % half-width, at
    /// most 0.25 cores used by others, 5 minutes at most.
    pub fn standard() -> Protocol {
        Protocol {
            warm_up: Duration::from_millis(300),
            block: Duration::from_millis(15),
            min_round: Duration::from_millis(200),
            min_rounds: 12,
            max_rounds: 400,
            max_time: Duration::from_secs(300),
            target: 0.03,
            quiet: 0.25,
        }
    }

    /// A fast run that checks the machinery (tests, CI), not the machine.
    pub fn quick() -> Protocol {
        Protocol {
            warm_up: Duration::ZERO,
            block: Duration::ZERO,
            min_round: Duration::ZERO,
            min_rounds: 6,
            max_rounds: 6,
            max_time: Duration::from_secs(60),
            target: 1.0,
            quiet: f64::INFINITY,
        }
    }
}

/// One subject's frame times.
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    /// Frames rendered per round.
    pub frames_per_round: usize,
    /// The fastest frame of all kept rounds, ms.
    pub min_ms: f64,
    /// The median over kept rounds of the round's median frame, ms.
    pub median_ms: f64,
    /// 95 % order-statistic interval of that median, ms.
    pub ci_lo_ms: f64,
    /// Upper end of the interval, ms.
    pub ci_hi_ms: f64,
    /// The checksum every frame had.
    pub checksum: u64,
}

/// The ratio `t_a / t_b` of two subjects' times, formed within each round.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ratio {
    /// Index of the numerator subject.
    pub a: usize,
    /// Index of the denominator subject.
    pub b: usize,
    /// Median over kept rounds.
    pub median: f64,
    /// 95 % order-statistic interval of the median.
    pub lo: f64,
    /// Upper end of the interval.
    pub hi: f64,
}

impl Ratio {
    /// Half the interval's width as a share of the median.
    pub fn half_width(&self) -> f64 {
        relative_half_width(self.lo, self.median, self.hi)
    }
}

/// What one run of the protocol measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Per subject, in the order given.
    pub timings: Vec<Timing>,
    /// Per requested pair, in the order given.
    pub ratios: Vec<Ratio>,
    /// Rounds kept.
    pub rounds: usize,
    /// Rounds discarded by the quiet gate (and redone).
    pub redone: usize,
    /// Mean CPU use of other processes during the kept rounds, in cores
    /// (NaN where `/proc/stat` cannot be read).
    pub load: f64,
    /// The largest such use in a kept round, in cores.
    pub load_max: f64,
    /// The stopping rule was not met: the round or time cap ended the run
    /// (never set for a fixed number of rounds that all ran).
    pub capped: bool,
    /// Fewer than [`Protocol::min_rounds`] quiet rounds could be had before
    /// the time cap, so noisy rounds were kept too.
    pub noisy: bool,
    /// Visits the rounds were taken in ([`Run::advance`]; 1 for
    /// [`Protocol::measure`]).
    pub visits: usize,
}

/// Half the width of `lo..hi` as a share of `mid`.
pub fn relative_half_width(lo: f64, mid: f64, hi: f64) -> f64 {
    if mid > 0.0 {
        (hi - lo) / 2.0 / mid
    } else {
        f64::INFINITY
    }
}

/// The median of `v` (NaN when empty).
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => s[n / 2],
        _ => (s[n / 2 - 1] + s[n / 2]) / 2.0,
    }
}

/// The 95 % distribution-free interval of the median of `v`:
/// `(x_(l), x_(n+1−l))` of the sorted values, with `l` the largest rank
/// such that `P(B < l) ≤ 2.5 %` for `B ~ binomial(n, ½)`; its coverage is at
/// least 95 % whatever the distribution (for continuous ones). With fewer
/// than 6 values no such rank exists and the whole range is returned.
pub fn median_interval(v: &[f64]) -> (f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let l = order_rank(n);
    if l == 0 {
        return (s[0], s[n - 1]);
    }
    (s[l - 1], s[n - l])
}

/// The rank `l` of [`median_interval`] for `n` values (0: none exists).
pub fn order_rank(n: usize) -> usize {
    // P(B ≤ j) accumulated in log space (no underflow of 2^-n).
    let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
    let mut ln_pmf = ln_half_n; // P(B = 0)
    let mut cdf = 0.0;
    let mut l = 0;
    for j in 0..n {
        cdf += ln_pmf.exp(); // P(B ≤ j)
        if cdf > 0.025 {
            break;
        }
        l = j + 1; // P(B < j + 1) ≤ 2.5 %
        ln_pmf += ((n - j) as f64 / (j + 1) as f64).ln();
    }
    l.min(n / 2)
}

/// CPU time of the whole machine and of this process, from `/proc`.
#[derive(Clone, Copy, Debug)]
struct CpuSample {
    /// Non-idle ticks of all CPUs.
    busy: u64,
    /// All ticks of all CPUs (idle included).
    total: u64,
    /// Ticks of this process (user + system, all threads).
    own: u64,
    /// CPUs counted.
    cpus: u64,
}

impl CpuSample {
    fn read() -> Option<CpuSample> {
        let stat = std::fs::read_to_string("/proc/stat").ok()?;
        let own = std::fs::read_to_string("/proc/self/stat").ok()?;
        parse_cpu(&stat, &own)
    }
}

/// Parses `/proc/stat` and `/proc/self/stat`.
fn parse_cpu(stat: &str, own: &str) -> Option<CpuSample> {
    let mut lines = stat.lines();
    let head = lines.next()?;
    let mut f = head.split_whitespace();
    if f.next()? != "cpu" {
        return None;
    }
    // user nice system idle iowait irq softirq steal (guest time is
    // already counted in user).
    let v: Vec<u64> = f.take(8).map(|x| x.parse().ok()).collect::<Option<_>>()?;
    if v.len() < 5 {
        return None;
    }
    let get = |i: usize| v.get(i).copied().unwrap_or(0);
    let idle = get(3) + get(4);
    let total: u64 = v.iter().sum();
    let cpus = lines
        .filter(|l| {
            l.strip_prefix("cpu")
                .is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()))
        })
        .count() as u64;
    // /proc/self/stat: "pid (comm) state ..." — comm may hold spaces, so
    // count fields after the last ')': utime and stime are fields 14, 15.
    let rest = &own[own.rfind(')')? + 1..];
    let g: Vec<&str> = rest.split_whitespace().collect();
    let utime: u64 = g.get(11)?.parse().ok()?;
    let stime: u64 = g.get(12)?.parse().ok()?;
    Some(CpuSample {
        busy: total - idle,
        total,
        own: utime + stime,
        cpus: cpus.max(1),
    })
}

/// Cores used by other processes between two samples.
fn other_cores(a: &CpuSample, b: &CpuSample) -> f64 {
    let total = b.total.saturating_sub(a.total);
    if total == 0 {
        return 0.0;
    }
    let busy = b.busy.saturating_sub(a.busy);
    let own = b.own.saturating_sub(a.own);
    let other = busy.saturating_sub(own);
    other as f64 / total as f64 * b.cpus as f64
}

impl Protocol {
    /// Times `subjects` under the protocol and forms the ratio of each pair
    /// `(a, b)` (`t_a / t_b`) within every round; the stopping rule watches
    /// every pair.
    pub fn measure(
        &self,
        subjects: &mut [&mut dyn Subject],
        pairs: &[(usize, usize)],
    ) -> Result<Measurement, String> {
        self.measure_watching(subjects, pairs, pairs.len())
    }

    /// [`measure`](Protocol::measure) with a stopping rule that watches only
    /// the first `watched` pairs (the figures a run exists for); the others
    /// are reported all the same, with their intervals.
    pub fn measure_watching(
        &self,
        subjects: &mut [&mut dyn Subject],
        pairs: &[(usize, usize)],
        watched: usize,
    ) -> Result<Measurement, String> {
        let mut run = self.start(subjects, pairs, watched)?;
        run.advance(subjects, usize::MAX)?;
        run.finish()
    }

    /// Starts a measurement that can be taken in several visits: checks
    /// the pairs, warms every subject up and sizes its block. Between
    /// visits ([`Run::advance`]) the caller may measure other things, so
    /// that a long measurement of many scenes spreads each scene's rounds
    /// over the whole run instead of one stretch of it; the time cap counts
    /// only the run's own time.
    pub fn start(
        &self,
        subjects: &mut [&mut dyn Subject],
        pairs: &[(usize, usize)],
        watched: usize,
    ) -> Result<Run, String> {
        let m = subjects.len();
        if m == 0 {
            return Err("nothing to time".into());
        }
        if let Some(&(a, b)) = pairs.iter().find(|&&(a, b)| a >= m || b >= m) {
            return Err(format!("pair ({a}, {b}) names a subject beyond {m}"));
        }
        let start = Instant::now();
        // Warm-up: untimed frames, which also give each subject's frame time.
        let mut checksums = Vec::with_capacity(m);
        let mut estimate = Vec::with_capacity(m);
        for s in subjects.iter_mut() {
            let t0 = Instant::now();
            s.frame()?;
            let sum = s.checksum();
            let mut times = Vec::new();
            loop {
                let t = Instant::now();
                s.frame()?;
                times.push(t.elapsed().as_secs_f64());
                check(s.checksum(), sum)?;
                if t0.elapsed() >= self.warm_up {
                    break;
                }
            }
            checksums.push(sum);
            estimate.push(median(&times).max(1e-9));
        }
        // Blocks: ⌈block / frame⌉ frames, scaled up so a round reaches min_round.
        let round_est: f64 = estimate
            .iter()
            .map(|&t| t * frames_for(self.block.as_secs_f64(), t) as f64)
            .sum();
        let stretch = (self.min_round.as_secs_f64() / round_est.max(1e-9)).max(1.0);
        let frames: Vec<usize> = estimate
            .iter()
            .map(|&t| frames_for(self.block.as_secs_f64() * stretch, t))
            .collect();
        let min_rounds = self.min_rounds.clamp(1, self.max_rounds.max(1));
        Ok(Run {
            protocol: self.clone(),
            pairs: pairs.to_vec(),
            watched: watched.min(pairs.len()),
            checksums,
            frames,
            kept: Vec::new(),
            fastest: vec![f64::INFINITY; m],
            noisy_rounds: Vec::new(),
            loads: Vec::new(),
            redone: 0,
            round: 0,
            capped: false,
            done: false,
            min_rounds,
            // Fixed rounds (min = max): no stopping rule, so reaching them is no cap.
            fixed: min_rounds >= self.max_rounds,
            spent: start.elapsed(),
            visits: 1,
        })
    }
}

/// A measurement under way ([`Protocol::start`]): the rounds kept so far.
#[derive(Clone, Debug)]
pub struct Run {
    protocol: Protocol,
    pairs: Vec<(usize, usize)>,
    watched: usize,
    checksums: Vec<u64>,
    frames: Vec<usize>,
    /// Per kept round, per subject: the block's median frame time, ms.
    kept: Vec<Vec<f64>>,
    fastest: Vec<f64>,
    noisy_rounds: Vec<(Vec<f64>, Vec<f64>, f64)>,
    loads: Vec<f64>,
    redone: usize,
    round: usize,
    capped: bool,
    done: bool,
    min_rounds: usize,
    fixed: bool,
    /// Time spent in this run (warm-up and visits), for the time cap.
    spent: Duration,
    visits: usize,
}

impl Run {
    /// Whether the stopping rule is met or a cap was reached.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Rounds kept so far.
    pub fn rounds(&self) -> usize {
        self.kept.len()
    }

    /// Visits so far (the warm-up's included).
    pub fn visits(&self) -> usize {
        self.visits
    }

    /// Takes up to `rounds` more kept rounds (rounds the quiet gate
    /// discards do not count), stopping early when the stopping rule is met
    /// or a cap is reached. A visit after the first starts with one untimed
    /// frame of every subject, so that a visit's first block does not pay
    /// for what the caller did in between. Returns whether the run is done.
    pub fn advance(
        &mut self,
        subjects: &mut [&mut dyn Subject],
        rounds: usize,
    ) -> Result<bool, String> {
        let m = self.frames.len();
        if subjects.len() != m {
            return Err(format!("{} subjects given to a run of {m}", subjects.len()));
        }
        if self.done {
            return Ok(true);
        }
        let t0 = Instant::now();
        let spent = self.spent;
        if self.round > 0 {
            self.visits += 1;
            for (s, &sum) in subjects.iter_mut().zip(&self.checksums) {
                s.frame()?;
                check(s.checksum(), sum)?;
            }
        }
        let p = &self.protocol;
        let target = self.kept.len().saturating_add(rounds);
        let mut block_times = Vec::new();
        while self.kept.len() < target {
            if self.kept.len() >= p.max_rounds {
                self.capped = !self.fixed;
                self.done = true;
                break;
            }
            if spent + t0.elapsed() >= p.max_time {
                self.capped = true;
                self.done = true;
                break;
            }
            let order = round_order(m, self.round);
            self.round += 1;
            let before = CpuSample::read();
            let mut values = vec![0.0; m];
            let mut mins = vec![f64::INFINITY; m];
            for &i in &order {
                block_times.clear();
                for _ in 0..self.frames[i] {
                    let t = Instant::now();
                    subjects[i].frame()?;
                    block_times.push(t.elapsed().as_secs_f64() * 1e3);
                }
                // The block's last frame is checked, untimed (as criterion's
                // benches check each sample's last frame).
                check(subjects[i].checksum(), self.checksums[i])?;
                values[i] = median(&block_times);
                mins[i] = block_times.iter().copied().fold(f64::INFINITY, f64::min);
            }
            let load = match (before, CpuSample::read()) {
                (Some(a), Some(b)) => other_cores(&a, &b),
                _ => f64::NAN,
            };
            if load > p.quiet {
                self.redone += 1;
                self.noisy_rounds.push((values, mins, load));
                continue;
            }
            for (f, &t) in self.fastest.iter_mut().zip(&mins) {
                *f = f.min(t);
            }
            self.kept.push(values);
            self.loads.push(load);
            if !self.fixed
                && is_look(self.kept.len(), self.min_rounds)
                && stopping_met(&self.kept, &self.pairs[..self.watched], p.target)
            {
                self.done = true;
                break;
            }
        }
        self.spent = spent + t0.elapsed();
        Ok(self.done)
    }

    /// The measurement: every subject's time and every pair's ratio with
    /// their intervals. A run that was not done is marked capped.
    pub fn finish(mut self) -> Result<Measurement, String> {
        let m = self.frames.len();
        let capped = self.capped || !self.done;
        // Too few quiet rounds before the cap: keep the noisy ones, and say so.
        let noisy = self.kept.len() < self.min_rounds && self.redone > 0;
        if noisy {
            for (values, mins, load) in std::mem::take(&mut self.noisy_rounds) {
                for (f, &t) in self.fastest.iter_mut().zip(&mins) {
                    *f = f.min(t);
                }
                self.kept.push(values);
                self.loads.push(load);
            }
        }
        let kept = &self.kept;
        if kept.is_empty() {
            return Err("no round could be timed before the time cap".into());
        }
        let timings = (0..m)
            .map(|i| {
                let v: Vec<f64> = kept.iter().map(|r| r[i]).collect();
                let (lo, hi) = median_interval(&v);
                Timing {
                    frames_per_round: self.frames[i],
                    min_ms: self.fastest[i],
                    median_ms: median(&v),
                    ci_lo_ms: lo,
                    ci_hi_ms: hi,
                    checksum: self.checksums[i],
                }
            })
            .collect();
        let ratios = self
            .pairs
            .iter()
            .map(|&(a, b)| {
                let v = round_ratios(kept, a, b);
                let (lo, hi) = median_interval(&v);
                Ratio {
                    a,
                    b,
                    median: median(&v),
                    lo,
                    hi,
                }
            })
            .collect();
        let finite: Vec<f64> = self
            .loads
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        Ok(Measurement {
            timings,
            ratios,
            rounds: kept.len(),
            redone: self.redone,
            load: if finite.is_empty() {
                f64::NAN
            } else {
                finite.iter().sum::<f64>() / finite.len() as f64
            },
            load_max: finite.iter().copied().fold(f64::NAN, f64::max),
            capped,
            noisy,
            visits: self.visits,
        })
    }
}

fn check(got: u64, want: u64) -> Result<(), String> {
    if got == want {
        Ok(())
    } else {
        Err(format!(
            "a timed frame's checksum {got:016x} is not the first frame's {want:016x}"
        ))
    }
}

/// Frames of `frame` seconds in a block of `block` seconds: at least one.
fn frames_for(block: f64, frame: f64) -> usize {
    ((block / frame).ceil() as usize).clamp(1, 100_000)
}

/// The order of the subjects in round `r`: a permutation drawn afresh for
/// every round (Fisher–Yates on a fixed-seed generator, so runs repeat), so
/// that which configuration runs before which — and leaves its cache and
/// clock state to the next — is randomised rather than tied to a neighbour.
pub fn round_order(m: usize, r: usize) -> Vec<usize> {
    let mut x = 0x9e37_79b9_7f4a_7c15u64 ^ (r as u64).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let _ = next();
    let mut v: Vec<usize> = (0..m).collect();
    for i in (1..m).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
    v
}

/// Whether the stopping rule looks after `k` kept rounds: at `min`, then
/// at round counts growing by half each time (12, 18, 27, 41, 62, …). Few
/// looks keep the optional-stopping bias of the intervals small.
pub fn is_look(k: usize, min: usize) -> bool {
    let mut n = min.max(1);
    while n < k {
        n += n.div_ceil(2);
    }
    n == k
}

fn round_ratios(kept: &[Vec<f64>], a: usize, b: usize) -> Vec<f64> {
    kept.iter().map(|r| r[a] / r[b]).collect()
}

fn stopping_met(kept: &[Vec<f64>], pairs: &[(usize, usize)], target: f64) -> bool {
    let within = |v: &[f64]| {
        let (lo, hi) = median_interval(v);
        relative_half_width(lo, median(v), hi) <= target
    };
    if pairs.is_empty() {
        (0..kept[0].len()).all(|i| within(&kept.iter().map(|r| r[i]).collect::<Vec<_>>()))
    } else {
        pairs
            .iter()
            .all(|&(a, b)| within(&round_ratios(kept, a, b)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_ranks_match_the_binomial_tables() {
        // Classic table of the distribution-free 95 % interval of a median
        // (e.g. Conover, Practical Nonparametric Statistics): n → rank l.
        for (n, l) in [
            (5, 0),
            (6, 1),
            (8, 1),
            (9, 2),
            (11, 2),
            (12, 3),
            (13, 3),
            (14, 3),
            (15, 4),
            (20, 6),
            (30, 10),
            (50, 18),
            (100, 40),
        ] {
            assert_eq!(order_rank(n), l, "n = {n}");
        }
        // Large n: close to n/2 − 0.98·√n, never past the median.
        let l = order_rank(1000);
        assert!((468..=470).contains(&l), "{l}");
    }

    #[test]
    fn the_interval_covers_the_median_about_95_percent_of_the_time() {
        // Deterministic pseudo-random samples of a skewed distribution with a
        // known median (exponential: ln 2).
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let (trials, n) = (4000, 25);
        let mut covered = 0;
        for _ in 0..trials {
            let v: Vec<f64> = (0..n).map(|_| -(1.0 - uniform()).ln()).collect();
            let (lo, hi) = median_interval(&v);
            covered += usize::from(lo <= std::f64::consts::LN_2 && std::f64::consts::LN_2 <= hi);
        }
        let share = covered as f64 / trials as f64;
        // The exact coverage for n = 25, l = 8 is 95.7 %.
        assert!((0.945..0.97).contains(&share), "{share}");
    }

    #[test]
    fn round_orders_are_permutations_that_vary() {
        for m in 1..12 {
            for r in 0..50 {
                let mut v = round_order(m, r);
                v.sort();
                assert_eq!(v, (0..m).collect::<Vec<_>>());
            }
        }
        // Over many rounds every subject directly follows each other one.
        let m = 11;
        let mut follows = vec![vec![0usize; m]; m];
        for r in 0..400 {
            let o = round_order(m, r);
            for w in o.windows(2) {
                follows[w[1]][w[0]] += 1;
            }
        }
        for (i, row) in follows.iter().enumerate() {
            for (j, &k) in row.iter().enumerate() {
                if i != j {
                    // 400 rounds · 10/110 ≈ 36 expected.
                    assert!((15..70).contains(&k), "{i} after {j}: {k}");
                }
            }
        }
        assert_eq!(round_order(5, 3), round_order(5, 3));
    }

    #[test]
    fn looks_grow_by_half() {
        let looks: Vec<usize> = (1..100).filter(|&k| is_look(k, 12)).collect();
        assert_eq!(looks, [12, 18, 27, 41, 62, 93]);
        assert!(!is_look(5, 12) && is_look(6, 6));
    }

    /// The coverage the stopping rule leaves: i.i.d. log-normal per-round
    /// ratios around a true median of 1, with the protocol's schedule of
    /// looks and target. The measured coverage is published in
    /// docs/method.md §5.1 (95.3 % for these settings).
    #[test]
    fn the_stopping_rule_keeps_the_coverage_near_nominal() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (trials, mut covered) = (3000, 0);
        for _ in 0..trials {
            let mut v: Vec<f64> = Vec::new();
            loop {
                // Box–Muller: σ = 4 % per round.
                let z = (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
                v.push((0.04 * z).exp());
                let (lo, hi) = median_interval(&v);
                let stop = v.len() >= 400
                    || (is_look(v.len(), 12) && relative_half_width(lo, median(&v), hi) <= 0.03);
                if stop {
                    covered += usize::from(lo <= 1.0 && 1.0 <= hi);
                    break;
                }
            }
        }
        let share = covered as f64 / trials as f64;
        eprintln!("coverage with the stopping rule: {share:.3}");
        assert!((0.90..0.99).contains(&share), "coverage {share}");
    }

    #[test]
    fn proc_stat_is_parsed_and_other_processes_separated() {
        let stat = "cpu  100 0 50 800 10 0 5 0 0 0\ncpu0 50 0 25 400 5 0 3 0 0 0\ncpu1 50 0 25 400 5 0 2 0 0 0\nintr 1\n";
        let own = "1234 (my (odd) name) R 1 2 3 4 5 6 7 8 9 10 40 20 0 0 20 0 1 0\n";
        let a = parse_cpu(stat, own).unwrap();
        assert_eq!((a.busy, a.total, a.own, a.cpus), (155, 965, 60, 2));
        // 100 more ticks of all CPUs: 60 busy, 30 of them ours → 30 others'
        // of 100 ticks of 2 CPUs = 0.6 cores.
        let stat2 = "cpu  150 0 60 840 10 0 5 0 0 0\ncpu0 1\ncpu1 1\n";
        let own2 = "1234 (my (odd) name) R 1 2 3 4 5 6 7 8 9 10 60 30 0 0 20 0 1 0\n";
        let b = parse_cpu(stat2, own2).unwrap();
        assert!((other_cores(&a, &b) - 0.6).abs() < 1e-12);
        assert!(parse_cpu("intr 1\n", own).is_none());
    }

    /// A subject whose "frames" take a set time and whose output can change.
    struct Sleeper {
        ms: f64,
        sum: u64,
        flip_after: Option<usize>,
        frames: usize,
    }

    impl Subject for Sleeper {
        fn frame(&mut self) -> Result<(), String> {
            let t = Instant::now();
            while t.elapsed().as_secs_f64() * 1e3 < self.ms {
                std::hint::spin_loop();
            }
            self.frames += 1;
            if self.flip_after.is_some_and(|k| self.frames > k) {
                self.sum ^= 1;
            }
            Ok(())
        }
        fn checksum(&self) -> u64 {
            self.sum
        }
    }

    #[test]
    fn a_changing_frame_fails_the_measurement() {
        let mut s = Sleeper {
            ms: 0.0,
            sum: 7,
            flip_after: Some(4),
            frames: 0,
        };
        let err = Protocol::quick().measure(&mut [&mut s], &[]).unwrap_err();
        assert!(err.contains("checksum"), "{err}");
    }

    #[test]
    fn ratios_of_spinning_subjects_come_out_with_their_intervals() {
        // Not a timing test: spinning for 0.4 and 0.1 ms gives a ratio of
        // about 4 on any machine; only the machinery's output is checked.
        let mut a = Sleeper {
            ms: 0.4,
            sum: 1,
            flip_after: None,
            frames: 0,
        };
        let mut b = Sleeper {
            ms: 0.1,
            sum: 2,
            flip_after: None,
            frames: 0,
        };
        let m = Protocol::quick()
            .measure(&mut [&mut a, &mut b], &[(0, 1), (1, 0)])
            .unwrap();
        assert_eq!(m.rounds, 6);
        assert_eq!(m.timings.len(), 2);
        let r = m.ratios[0];
        assert!(r.lo <= r.median && r.median <= r.hi);
        assert!(r.median > 1.5, "{r:?}");
        assert!(m.ratios[1].median < 1.0);
        assert_eq!(m.timings[1].checksum, 2);
        for t in &m.timings {
            assert!(
                t.min_ms <= t.median_ms && t.ci_lo_ms <= t.median_ms && t.median_ms <= t.ci_hi_ms
            );
        }
        let bad = Protocol::quick().measure(&mut [&mut a], &[(0, 3)]);
        assert!(bad.is_err());
    }

    #[test]
    fn a_run_taken_in_visits_keeps_its_rounds_and_checks_every_visit() {
        let sleeper = |ms, sum| Sleeper {
            ms,
            sum,
            flip_after: None,
            frames: 0,
        };
        let (mut a, mut b) = (sleeper(0.2, 1), sleeper(0.1, 2));
        let p = Protocol {
            max_rounds: 10,
            min_rounds: 10,
            ..Protocol::quick()
        };
        let mut run = p.start(&mut [&mut a, &mut b], &[(0, 1)], 1).unwrap();
        assert!(!run.advance(&mut [&mut a, &mut b], 4).unwrap());
        assert_eq!((run.rounds(), run.visits()), (4, 1));
        // Another subject list of the wrong length is refused.
        assert!(run.advance(&mut [&mut a], 4).is_err());
        assert!(!run.advance(&mut [&mut a, &mut b], 4).unwrap());
        assert!(run.advance(&mut [&mut a, &mut b], 4).unwrap());
        assert_eq!((run.rounds(), run.visits()), (10, 3));
        let m = run.finish().unwrap();
        assert_eq!((m.rounds, m.visits, m.capped), (10, 3, false));
        assert!(m.ratios[0].median > 1.2, "{:?}", m.ratios[0]);
        let mut run = p.start(&mut [&mut a, &mut b], &[(0, 1)], 1).unwrap();
        run.advance(&mut [&mut a, &mut b], 2).unwrap();
        // A visit's re-entry frame is checked like every other.
        b.sum ^= 1;
        assert!(run.advance(&mut [&mut a, &mut b], 2).is_err());
        // A run left before it was done says so.
        let mut run = p.start(&mut [&mut a], &[], 0).unwrap();
        run.advance(&mut [&mut a], 7).unwrap();
        let m = run.finish().unwrap();
        assert!(m.capped && m.rounds == 7);
    }
}
