//! One way to time frames, for every command that does (`bench`, `compare`): warm-up frames,
//! then timed ones, each by the wall clock from submit to done (the device waited for) and,
//! where the adapter has them, by the GPU's timestamps around the passes; min and median.
//!
//! The wall clock is what a user waits; timestamps leave out submission and, on a software
//! adapter, can mislead (lavapipe's read 4.2 s for a frame whose run took 8.3 s), so tables say
//! which timer they report.
//!
//! Uses: nothing; used by: `crate`, `bench::presets`, `bench::sky_table`, `bench::sweeps`,
//! `compare`.

use crate::Failure;
use std::time::Instant;

/// The times (ms) of the timed frames.
pub struct Timings {
    /// Submit to done, by the wall clock.
    pub wall_ms: Vec<f64>,
    /// By the GPU's timestamps, for the frames that had them.
    pub gpu_ms: Vec<f64>,
}

/// Times `frames` frames (at least one) after `warmup` untimed ones. `frame` draws one and
/// returns its GPU time where the adapter has timestamps; `after_each` runs after every frame
/// (a progress bar). Ctrl-C stops it ([`Failure::Cancelled`]).
pub fn time_frames(
    gpu: &airlight_gpu::Gpu,
    warmup: usize,
    frames: usize,
    mut frame: impl FnMut() -> Option<f64>,
    mut after_each: impl FnMut(),
) -> Result<Timings, Failure> {
    let wait = || gpu.device.poll(airlight_gpu::wgpu::PollType::wait_indefinitely()).map(|_| ());
    let mut t = Timings { wall_ms: Vec::new(), gpu_ms: Vec::new() };
    for k in 0..warmup + frames.max(1) {
        if crate::CANCEL.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(Failure::Cancelled);
        }
        let start = Instant::now();
        let stamped = frame();
        wait().map_err(|e| Failure::Other(format!("the device did not finish a frame: {e}")))?;
        if k >= warmup {
            t.wall_ms.push(start.elapsed().as_secs_f64() * 1e3);
            t.gpu_ms.extend(stamped);
        }
        after_each();
    }
    Ok(t)
}

impl Timings {
    /// The minimum and the median by the wall clock.
    pub fn wall(&self) -> (f64, f64) {
        min_median(&self.wall_ms)
    }

    /// The median by the GPU's timestamps where every timed frame had them, else by the wall
    /// clock; and which timer that is.
    pub fn median(&self) -> (f64, &'static str) {
        if !self.gpu_ms.is_empty() && self.gpu_ms.len() == self.wall_ms.len() {
            (crate::median(self.gpu_ms.clone()), "GPU timestamps")
        } else {
            (crate::median(self.wall_ms.clone()), "wall, submit to done")
        }
    }
}

/// The minimum and the median of timings.
pub fn min_median(v: &[f64]) -> (f64, f64) {
    (v.iter().copied().fold(f64::INFINITY, f64::min), crate::median(v.to_vec()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_median_and_the_timer_reported() {
        assert_eq!(min_median(&[3.0, 1.0, 2.0, 5.0]), (1.0, 3.0));
        let both = Timings { wall_ms: vec![4.0, 6.0, 5.0], gpu_ms: vec![2.0, 1.0, 3.0] };
        assert_eq!(both.median(), (2.0, "GPU timestamps"));
        // A frame without a timestamp: the wall clock is what every frame has.
        let some = Timings { wall_ms: vec![4.0, 6.0, 5.0], gpu_ms: vec![2.0, 1.0] };
        assert_eq!(some.median(), (5.0, "wall, submit to done"));
        assert_eq!(some.wall(), (4.0, 5.0));
    }
}
