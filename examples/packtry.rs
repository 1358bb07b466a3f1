use shockbed::parcels::{MassModel, PackingSpec, packing::pack};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let phi: f64 = args[1].parse().unwrap();
    let len: f64 = args[2].parse().unwrap();
    let span: f64 = args[3].parse().unwrap();
    let spec = PackingSpec::<2> { extent: [len, span], periodic: [false, true], phi_target: phi, d_min: 4e-4, d_max: 7.5e-4, rho_p: 2500.0, mass_model: MassModel::Sphere, particle_diameter: 1e-4, stiffness: 2.25e7, max_overlap_rel: 0.01, seed: 1 };
    let t = std::time::Instant::now();
    match pack(&spec) {
        Ok(p) => println!("n {} phi {} maxov {} steps {} time {:.2}", p.parcels.len(), p.phi_achieved, p.max_overlap_rel, p.steps, t.elapsed().as_secs_f64()),
        Err(e) => println!("err {e} time {:.2}", t.elapsed().as_secs_f64()),
    }
}
