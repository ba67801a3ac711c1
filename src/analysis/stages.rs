//! The four stages of the flow (paper §3, fig 8b), detected from the time series of the
//! maximum granular thickness `max h_l(t)`.
//!
//! In log time `s = log10 t`, with the rate `r = d(max h_l)/ds` between consecutive samples:
//!
//! * stage 1 (levee formation) is the fast initial rise; it ends (`t_12`) at the first sample
//!   after the largest rise rate where `r` falls below [`RISE_FRACTION`] of that largest rate;
//! * stage 2 (viscous pushing) is the weaker rise that follows, up to the maximum of
//!   `max h_l`, where stage 3 begins (`t_23`);
//! * stage 3 (levee break-off) is the decrease after the maximum; stage 4 (containment) begins
//!   (`t_34`) at the first sample after which `|r|` stays below [`PLATEAU_FRACTION`] of the
//!   largest decrease rate for the rest of the run.
//!
//! A transition that does not happen before the end of the run is `None` (e.g. with
//! `μ_s = 0`, where no levee forms and `max h_l` never decreases, or a run stopped early).
//! The detection assumes output times roughly evenly spaced in log time (the default
//! `output.per_decade` series); only samples with `t > 0` are used.

/// Stage 1 ends when the rise rate falls below this fraction of its largest value.
pub const RISE_FRACTION: f64 = 0.25;
/// Stage 4 begins when the rate stays below this fraction of the largest decrease rate.
pub const PLATEAU_FRACTION: f64 = 0.05;
/// The decrease after the maximum must exceed this fraction of the rise for stage 3 to count.
pub const MIN_DROP_FRACTION: f64 = 0.02;

/// Transition times between the four stages (dimensionless, like the run's times).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stages {
    /// End of stage 1 / start of stage 2.
    pub t_12: Option<f64>,
    /// End of stage 2 / start of stage 3 (time of the maximum of `max h_l`).
    pub t_23: Option<f64>,
    /// End of stage 3 / start of stage 4.
    pub t_34: Option<f64>,
    /// The maximum of `max h_l` over the run.
    pub peak: f64,
    /// `max h_l` at the last sample.
    pub last: f64,
}

impl Stages {
    /// The transitions as `(name, time)` pairs, `NaN` for those not reached.
    pub fn named(&self) -> [(&'static str, f64); 3] {
        let v = |t: Option<f64>| t.unwrap_or(f64::NAN);
        [
            ("t_12", v(self.t_12)),
            ("t_23", v(self.t_23)),
            ("t_34", v(self.t_34)),
        ]
    }

    /// One-line human-readable account.
    pub fn describe(&self) -> String {
        let f = |t: Option<f64>| t.map_or("not reached".to_string(), |t| format!("{t:.4e}"));
        format!(
            "stages (from max h_l): 1->2 at t = {}, 2->3 at t = {}, 3->4 at t = {}",
            f(self.t_12),
            f(self.t_23),
            f(self.t_34)
        )
    }
}

/// Detect the stages from samples `(t, max h_l)`; `t` increasing.
pub fn detect(t: &[f64], max_h_l: &[f64]) -> Stages {
    let (t, m): (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(max_h_l)
        .filter(|(t, m)| **t > 0.0 && t.is_finite() && m.is_finite())
        .map(|(t, m)| (*t, *m))
        .unzip();
    let mut st = Stages {
        peak: m.iter().copied().fold(f64::NAN, f64::max),
        last: m.last().copied().unwrap_or(f64::NAN),
        ..Stages::default()
    };
    if m.len() < 3 {
        return st;
    }
    let s: Vec<f64> = t.iter().map(|t| t.log10()).collect();
    let rate: Vec<f64> = (1..m.len())
        .map(|k| (m[k] - m[k - 1]) / (s[k] - s[k - 1]).max(1e-12))
        .collect(); // rate[k - 1] is between samples k - 1 and k
    let k_peak = (0..m.len())
        .max_by(|&a, &b| m[a].total_cmp(&m[b]))
        .unwrap_or(0);
    // stage 1 -> 2
    if k_peak >= 1 {
        let rise = &rate[..k_peak];
        let k_max = (0..rise.len())
            .max_by(|&a, &b| rise[a].total_cmp(&rise[b]))
            .unwrap_or(0);
        let r_max = rise[k_max];
        if r_max > 0.0 {
            st.t_12 = (k_max..rise.len())
                .find(|&k| rise[k] < RISE_FRACTION * r_max)
                .map(|k| t[k]);
        }
    }
    // stage 2 -> 3: a real decrease after the peak
    let rise_total = st.peak - m[0];
    let drop = st.peak - st.last;
    if k_peak + 1 < m.len() && drop > MIN_DROP_FRACTION * rise_total.max(0.0) && drop > 0.0 {
        st.t_23 = Some(t[k_peak]);
        let after = &rate[k_peak..];
        let r_drop = after.iter().copied().fold(0.0, |a: f64, r| a.max(-r));
        // last sample where |rate| is still large; stage 4 starts at the next sample
        let last_fast = (0..after.len())
            .rev()
            .find(|&k| after[k].abs() >= PLATEAU_FRACTION * r_drop);
        if let Some(k) = last_fast {
            let k_start = k_peak + k + 1; // sample index at the end of that interval
            if k_start + 1 < m.len() {
                st.t_34 = Some(t[k_start]);
            }
        }
    }
    st
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic fig-8b curve: fast rise to 1.2 around t ~ 0.05, slow rise to 1.3 by
    /// t = 300, decrease to 1.15 by t ~ 3000, then constant.
    fn synthetic() -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=70)
            .map(|k| 1e-2 * 10f64.powf(k as f64 / 10.0))
            .collect();
        let m = t
            .iter()
            .map(|&t: &f64| {
                let s = t.log10();
                let stage1 = 0.2 * (1.0 - (-t / 0.05).exp());
                let stage2 = 0.1 * ((s + 1.0) / 3.5).clamp(0.0, 1.0);
                let stage3 = -0.15 * ((s - 2.5) / 1.0).clamp(0.0, 1.0);
                1.0 + stage1 + stage2 + stage3
            })
            .collect();
        (t, m)
    }

    #[test]
    fn detects_the_synthetic_transitions() {
        let (t, m) = synthetic();
        let st = detect(&t, &m);
        let t12 = st.t_12.unwrap();
        assert!(t12 > 0.05 && t12 < 0.5, "{st:?}");
        let t23 = st.t_23.unwrap();
        assert!((t23.log10() - 2.5).abs() < 0.11, "{st:?}");
        let t34 = st.t_34.unwrap();
        assert!((t34.log10() - 3.5).abs() < 0.11, "{st:?}");
        assert!((st.peak - 1.3).abs() < 1e-3 && (st.last - 1.15).abs() < 1e-3);
    }

    #[test]
    fn monotone_rise_has_no_stage_three() {
        let (t, _) = synthetic();
        let m: Vec<f64> = t.iter().map(|t| 1.0 + 0.1 * (1.0 - (-t).exp())).collect();
        let st = detect(&t, &m);
        assert!(st.t_12.is_some());
        assert_eq!(st.t_23, None);
        assert_eq!(st.t_34, None);
        assert!(detect(&[0.0, 1.0], &[1.0, 1.1]).t_12.is_none());
    }
}
