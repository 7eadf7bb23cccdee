use nalgebra::Vector3;
use snow_common::{frames, image::hstack, PinholeCamera, RgbImage};
use snow_sim::{render::Renderer, weather::Weather, world::{World, WorldConfig}};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let wname = args.get(2).cloned().unwrap_or("clear".into());
    let alt: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(25.0);
    let t = std::time::Instant::now();
    let world = World::generate(seed, &WorldConfig::default());
    eprintln!("world {:?}", t.elapsed());
    let mut r = Renderer::new(PinholeCamera::from_hfov(320, 240, 70.0));
    let (p, hd) = world.roads[0].at(90.0);
    let g = world.height(p[0], p[1]);
    let pose = frames::pose(Vector3::new(p[0] + 3.0, p[1], g + alt), 0.02, -0.03, hd) * frames::base_to_optical();
    let w = Weather::for_condition(&wname, seed).unwrap();
    let t = std::time::Instant::now();
    let f = r.render(&world, &pose, &w, None, 7);
    eprintln!("first frame {:?}", t.elapsed());
    let t = std::time::Instant::now();
    for i in 0..10 { let _ = r.render(&world, &pose, &w, None, i); }
    eprintln!("per frame {:?}", t.elapsed() / 10);
    #[cfg(feature = "trace_stats")]
    eprintln!("coarse/px {}", snow_sim::render::COARSE_ITERS.load(std::sync::atomic::Ordering::Relaxed) as f64 / (11.0 * 320.0 * 240.0));
    #[cfg(feature = "trace_stats")]
    eprintln!("iters/px {}", snow_sim::render::TRACE_ITERS.load(std::sync::atomic::Ordering::Relaxed) as f64 / (11.0 * 320.0 * 240.0));
    let t = std::time::Instant::now();
    let rot = pose.rotation.to_rotation_matrix(); let o = pose.translation.vector; let mut acc = 0.0;
    for _ in 0..10 { for j in 0..240 { for i in 0..320 { let d = rot * r.cam.ray(i as f64 + 0.5, j as f64 + 0.5); acc += Renderer::trace(&world, &o, &d).unwrap_or(0.0); } } }
    eprintln!("trace only {:?} {acc}", t.elapsed() / 10);
    let d = f.depth.colorize(alt as f32 - 8.0, alt as f32 + 8.0);
    let m = RgbImage::from(&f.mask);
    hstack(&[&f.rgb, &d, &m], 4).save_png(std::path::Path::new(&format!("/tmp/frame_{seed}_{wname}.png"))).unwrap();
}
#[allow(dead_code)]
fn _unused() {}
