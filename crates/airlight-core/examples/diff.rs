use airlight_core::image::HdrImage;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let x = HdrImage::read_exr(std::path::Path::new(&a[1])).unwrap();
    let y = HdrImage::read_exr(std::path::Path::new(&a[2])).unwrap();
    let e = airlight_core::metrics::relative_errors(&x, &y);
    let mut v: Vec<(f64, usize)> = e.iter().enumerate().filter_map(|(i, e)| e.map(|e| (e, i))).collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (e, i) in v.iter().take(8) { println!("{} {} err {e:e} ref {:?}", i % x.width, i / x.width, y.pixels[*i].to_array()); }
}
