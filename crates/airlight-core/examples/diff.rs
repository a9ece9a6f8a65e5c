//! Compare two EXR images: relative RMSE, 99th percentile and worst pixels.
use airlight_core::image::HdrImage;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let x = HdrImage::read_exr(std::path::Path::new(&a[1])).unwrap();
    let y = HdrImage::read_exr(std::path::Path::new(&a[2])).unwrap();
    let s = airlight_core::metrics::compare(&x, &y);
    println!("rel RMSE {:.3e}  p99 {:.3e}  max {:.3e}  over {} pixels", s.relative_rmse, s.p99, s.max, s.pixels);
    let e = airlight_core::metrics::relative_errors(&x, &y);
    let mut v: Vec<(f64, usize)> = e.iter().enumerate().filter_map(|(i, e)| e.map(|e| (e, i))).collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (i, j) in [(200usize, 120usize), (50, 50), (350, 60), (200, 280), (100, 150)].into_iter().filter(|&(i, j)| i < x.width && j < x.height) {
        let (t, r) = (x.get(i, j), y.get(i, j));
        println!("  pixel ({i}, {j}): test {:?} ref {:?} ratio {:.4}", t.to_array(), r.to_array(), t.x / r.x);
    }
    if let Ok(row) = std::env::var("ROW") {
        let j: usize = row.parse().unwrap();
        for i in (0..x.width).step_by(8) {
            let (t, r) = (x.get(i, j), y.get(i, j));
            println!("  row {j} col {i}: test {:.4e} ref {:.4e} ratio {:.4}", t.x, r.x, t.x / r.x);
        }
    }
    if let Some(out) = a.get(3) {
        let mut heat = HdrImage::new(x.width, x.height);
        for (i, e) in e.iter().enumerate() {
            let e = e.unwrap_or(0.0);
            // 0 black, 1 % dark red, 10 % red, 100 % yellow.
            let l = ((e.max(1e-4)).log10() + 4.0) / 4.0;
            heat.pixels[i] = airlight_core::Rgb::new(l.clamp(0.0, 1.0), (l - 0.75).clamp(0.0, 1.0) * 4.0, 0.0);
        }
        heat.write_png(std::path::Path::new(out), 0.0, airlight_core::image::ToneMap::Clamp).unwrap();
    }
    for (e, i) in v.iter().take(4) {
        println!("  ({}, {}) err {e:.2e} test {:?} ref {:?}", i % x.width, i / x.width, x.pixels[*i].to_array(), y.pixels[*i].to_array());
    }
}
// (heat map written by main when a third argument is given)
