use magfix_core::{forward, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3};
use magfix_fit::joint::{fit_joint, JointOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
#[test]
fn explore2() {
    let r = Reference::new(50_000.0, 60.0).unwrap();
    let s = Matrix3::new(1.03, 0.01, 0.0, 0.01, 1.02, 0.0, 0.0, 0.0, 1.0);
    let i = Interference::new(Vector3::new(800.0, -600.0, 1500.0), s);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let nb = Normal::new(0.0, 20.0).unwrap();
    for (inc, azis) in [(60.0, vec![50.0, 60.0, 65.0, 68.0, 70.0, 70.53, 72.0, 75.0, 80.0, 90.0]), (45.0, vec![40.0, 50.0, 54.7, 60.0]), (32.0, vec![0.0, 20.0, 40.0])] {
        for azi in azis {
            let mut m = vec![];
            for k in 0..72 { let t = TrueAttitude { inc_deg: inc, azi_deg: azi, gtf_deg: 5.0 * k as f64 }; let x = forward(&t, &r, 1.0);
                for _ in 0..10 { m.push(Sample::new(x.g, i.apply(&x.b) + Vector3::new(nb.sample(&mut rng), nb.sample(&mut rng), nb.sample(&mut rng)))); } }
            let (ir, ar, dr) = (f64::to_radians(inc), f64::to_radians(azi), 60f64.to_radians());
            let sj = ir.cos() * dr.cos() - ir.sin() * ar.cos() * dr.sin();
            match fit_joint(&m, None, &r, &JointOptions { min_conditioning: 0.0, scale_mode: magfix_fit::joint::ScaleMode::Free, ..Default::default() }) {
                Ok(j) => println!("I={inc} A={azi} sj={sj:+.4} cond={:.4} bz={:.1}±{:.1} sxx={:.4} weak={:.2?}", j.conditioning, j.hard_iron.z, j.sigma_hard_iron_nt.z, j.soft_xy[(0,0)], j.weakest_combination),
                Err(e) => println!("I={inc} A={azi} sj={sj:+.4} err {e}"),
            }
        }
    }
}
