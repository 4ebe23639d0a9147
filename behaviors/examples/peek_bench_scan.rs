use sparta_behaviors::fusion::{bench_scan, integrate::UtIr, MapBuilder, Method};
use std::time::Instant;
fn best(mut f: impl FnMut()) -> std::time::Duration {
    (0..200).map(|_| { let t = Instant::now(); for _ in 0..200 { f(); } t.elapsed() / 200 }).min().unwrap()
}
fn main() {
    let (grid, scan, m) = bench_scan();
    let mut ut = UtIr::new(&grid);
    let (_, fp) = ut.integrate(&scan, &m);
    let fpc: usize = fp.rows().map(|(_, c)| c.len()).sum();
    println!("out footprint {fpc}");
    println!("per-scan min {:?}", best(|| { std::hint::black_box(ut.integrate(&scan, &m)); }));
    let mut b = MapBuilder::new(Method::UtIr, grid.clone(), m);
    println!("builder  min {:?}", best(|| b.integrate(std::hint::black_box(&scan))));
}
