use shockbed::parcels::random::{Random, STREAM_VELOCITY};
use shockbed::parcels::{
    ContactLaw, MassModel, NoExternal, PackingSpec, Simulation, packing::pack,
    verlet::smallest_contact_time,
};
fn main() {
    let threads: usize = std::env::var("T").map(|s| s.parse().unwrap()).unwrap_or(1);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(body);
}
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap();
    let f: Vec<&str> = s.rsplit(')').next().unwrap().split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}
fn body() {
    let args: Vec<String> = std::env::args().collect();
    let n: f64 = args[1].parse().unwrap();
    let steps: u64 = args[2].parse().unwrap();
    let side = (n * 0.2677e-6 / 0.8).sqrt();
    let spec = PackingSpec::<2> {
        extent: [side, side],
        periodic: [true, true],
        phi_target: 0.8,
        d_min: 4e-4,
        d_max: 7.5e-4,
        rho_p: 2500.0,
        mass_model: MassModel::Sphere,
        particle_diameter: 1e-4,
        stiffness: 2.25e7,
        max_overlap_rel: 0.01,
        seed: 1,
    };
    let t = std::time::Instant::now();
    let p = pack(&spec).unwrap();
    println!(
        "n {} phi {} maxov {} steps {} time {:.2}",
        p.parcels.len(),
        p.phi_achieved,
        p.max_overlap_rel,
        p.steps,
        t.elapsed().as_secs_f64()
    );
    let mut parcels = p.parcels;
    let mut r = Random::new(1, STREAM_VELOCITY);
    for v in parcels.velocity.iter_mut() {
        *v = r.unit_vector::<2>().map(|c| 10.0 * c);
    }
    let law = ContactLaw::new(2.25e7, 0.6);
    let dt = 0.05 * smallest_contact_time(&parcels.mass, &law);
    let mut sim = Simulation::new(parcels, p.domain, law, dt, 1e-4);
    let c0 = cpu();
    let t = std::time::Instant::now();
    sim.advance(steps, &mut NoExternal).unwrap();
    let s = t.elapsed().as_secs_f64();
    let c = cpu() - c0;
    println!(
        "cpu {c:.2} s: {:.1} ns/parcel-step cpu",
        c / (sim.parcels.len() as f64 * steps as f64) * 1e9
    );
    println!(
        "dt {dt:e} steps {steps} time {s:.3} rebuilds {} Mps {:.2} ns/ps {:.1} neighbours/parcel {:.2}",
        sim.rebuilds,
        sim.parcels.len() as f64 * steps as f64 / s / 1e6,
        s / (sim.parcels.len() as f64 * steps as f64) * 1e9,
        sim.neighbours().index.len() as f64 / sim.parcels.len() as f64
    );
}
