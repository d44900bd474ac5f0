//! The generic generator: a plan of attitudes per row, then interference,
//! noise, spikes and bursts from one ChaCha8 stream per purpose.

use crate::error::{SimError, invalid};
use crate::output::{GroupParams, OutlierKind, SimParams, SimRow, SimSpec, Simulation, TruthRow};
use crate::sensor::{ErrorSpec, HardIronSpec};
use magfix_core::{
    GUnit, Interference, Matrix3, Reference, Sample, TrueAttitude, Vector3, attitude, forward,
};
use rand::seq::index;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardNormal};

/// The rotation taking earth-frame (NED, magnetic north) vectors to the tool
/// frame of `att`: `v_tool = R v_ned`. Its first and third columns are the
/// forward model's north and down responses; the east column is the north one
/// at azimuth A − 90°.
///
/// ```
/// use magfix_sim::earth_to_tool;
/// use magfix_core::{forward, Reference, TrueAttitude, Vector3};
/// let att = TrueAttitude { inc_deg: 60.0, azi_deg: 79.0, gtf_deg: 30.0 };
/// let r = Reference::new(50_000.0, 72.0).unwrap();
/// let b = earth_to_tool(&att) * Vector3::new(r.bh_nt(), 0.0, r.bv_nt());
/// assert!((b - forward(&att, &r, 1.0).b).norm() < 1e-8);
/// ```
pub fn earth_to_tool(att: &TrueAttitude) -> Matrix3<f64> {
    let (si, ci) = att.inc_deg.to_radians().sin_cos();
    let (sa, ca) = att.azi_deg.to_radians().sin_cos();
    let (st, ct) = att.gtf_deg.to_radians().sin_cos();
    Matrix3::new(
        ci * ca * st + sa * ct,
        ci * sa * st - ca * ct,
        -si * st,
        ci * ca * ct - sa * st,
        ci * sa * ct + ca * st,
        -si * ct,
        si * ca,
        si * sa,
        ci,
    )
}

/// ChaCha stream ids, one per purpose.
pub(crate) mod stream {
    pub(crate) const INTERFERENCE: u64 = 0;
    pub(crate) const ATTITUDE: u64 = 1;
    pub(crate) const NOISE: u64 = 2;
    pub(crate) const SPIKES: u64 = 3;
    pub(crate) const BURSTS: u64 = 4;
}

pub(crate) fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

pub(crate) fn unit_vector(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
        );
        let n: f64 = v.norm();
        if n > 1e-6 {
            return v / n;
        }
    }
}

pub(crate) fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if lo < hi {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// What the generic generator needs per row.
pub(crate) struct Plan {
    pub(crate) group: usize,
    pub(crate) station: usize,
    pub(crate) sample: usize,
    pub(crate) md: Option<f64>,
    pub(crate) attitude: TrueAttitude,
    pub(crate) disturbance_ned: Option<[f64; 3]>,
    /// A hard iron replacing the group's (a BHA change).
    pub(crate) hard_iron: Option<[f64; 3]>,
}

/// One reading of the tool at `att`, the physics every simulation shares:
/// gravity `forward(att)` plus noise, and the magnetometer `S (B_true + b) +
/// n` with `B_true` the reference field plus the earth-frame disturbance
/// (NED, nT) rotated into the tool frame. The noise is drawn from `rng`,
/// gravity's three components first, then the magnetometer's.
pub(crate) struct Reading {
    /// Gravity with noise, in the unit of `one_g`.
    pub(crate) g: Vector3<f64>,
    /// The magnetometer without interference or disturbance, with the same
    /// noise (the reading a perfect correction recovers), nT.
    pub(crate) b_clean: Vector3<f64>,
    /// The magnetometer with interference, disturbance and noise, nT.
    pub(crate) b: Vector3<f64>,
    /// The disturbance in the tool frame, nT, when there is one.
    pub(crate) disturbance_tool: Option<Vector3<f64>>,
}

/// [`Reading`] at `att`; `noise` is (magnetometer, accelerometer).
pub(crate) fn reading(
    att: &TrueAttitude,
    reference: &Reference,
    one_g: f64,
    interf: &Interference,
    disturbance_ned: Option<[f64; 3]>,
    (noise_b, noise_g): (&Normal<f64>, &Normal<f64>),
    rng: &mut ChaCha8Rng,
) -> Reading {
    let ideal = forward(att, reference, one_g);
    let ng = Vector3::new(
        noise_g.sample(rng),
        noise_g.sample(rng),
        noise_g.sample(rng),
    );
    let nb = Vector3::new(
        noise_b.sample(rng),
        noise_b.sample(rng),
        noise_b.sample(rng),
    );
    let mut b_true = ideal.b;
    let disturbance_tool = disturbance_ned.map(|d| earth_to_tool(att) * Vector3::from(d));
    if let Some(d_tool) = disturbance_tool {
        b_true += d_tool;
    }
    Reading {
        g: ideal.g + ng,
        b_clean: ideal.b + nb,
        b: interf.apply(&b_true) + nb,
        disturbance_tool,
    }
}

pub(crate) fn generate(
    seed: u64,
    spec: SimSpec,
    reference: &Reference,
    g_unit: GUnit,
    errors: &ErrorSpec,
    groups: Vec<String>,
    plan: Vec<Plan>,
) -> Result<Simulation, SimError> {
    errors.validate()?;
    let n = plan.len();
    if (errors.bursts as u128) * (errors.burst_len as u128) > n as u128 {
        return Err(SimError::TooManyBursts {
            bursts: errors.bursts,
            burst_len: errors.burst_len,
            rows: n,
        });
    }
    let one_g = g_unit.one_g();
    // Group sizes and first rows (rows of a group are consecutive).
    let mut sizes = vec![0usize; groups.len()];
    let mut first = vec![usize::MAX; groups.len()];
    for (i, p) in plan.iter().enumerate() {
        sizes[p.group] += 1;
        first[p.group] = first[p.group].min(i);
    }
    if errors.bursts > 0 && sizes.iter().any(|&s| s < errors.burst_len) {
        return invalid(format!(
            "burst length {} exceeds the rows of a group (smallest group: {})",
            errors.burst_len,
            sizes.iter().min().copied().unwrap_or(0)
        ));
    }

    // Interference per group.
    let mut r_int = rng(seed, stream::INTERFERENCE);
    let soft = errors.soft_iron();
    let group_params: Vec<GroupParams> = groups
        .iter()
        .zip(&sizes)
        .map(|(name, &n_rows)| {
            let h = match errors.hard_iron {
                HardIronSpec::Fixed(h) => h,
                HardIronSpec::Random {
                    radial_max_nt,
                    axial_min_nt,
                    axial_max_nt,
                } => [
                    uniform(&mut r_int, [-radial_max_nt, radial_max_nt]),
                    uniform(&mut r_int, [-radial_max_nt, radial_max_nt]),
                    uniform(&mut r_int, [axial_min_nt, axial_max_nt]),
                ],
            };
            let mut s = [[0.0; 3]; 3];
            for (i, row) in s.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = soft[(i, j)];
                }
            }
            GroupParams {
                name: name.clone(),
                hard_iron_nt: h,
                soft_iron: s,
                n_rows,
            }
        })
        .collect();
    let interference: Vec<Interference> =
        group_params.iter().map(GroupParams::interference).collect();

    // Outliers: spikes (isolated), then bursts (which win over spikes).
    let mut kind = vec![OutlierKind::None; n];
    let mut was_spike = vec![false; n];
    let mut offset = vec![Vector3::zeros(); n];
    let n_spikes = (errors.spike_fraction * n as f64).round() as usize;
    let mut r_sp = rng(seed, stream::SPIKES);
    let mut spikes = index::sample(&mut r_sp, n, n_spikes.min(n)).into_vec();
    spikes.sort_unstable();
    for &i in &spikes {
        kind[i] = OutlierKind::Spike;
        offset[i] = unit_vector(&mut r_sp) * uniform(&mut r_sp, errors.spike_nt);
    }
    let mut r_bu = rng(seed, stream::BURSTS);
    for _ in 0..errors.bursts {
        let g = r_bu.random_range(0..groups.len());
        let start = first[g] + r_bu.random_range(0..=sizes[g] - errors.burst_len);
        let v = unit_vector(&mut r_bu) * uniform(&mut r_bu, errors.burst_nt);
        for i in start..start + errors.burst_len {
            was_spike[i] |= kind[i] == OutlierKind::Spike;
            kind[i] = OutlierKind::Burst;
            offset[i] = v;
        }
    }

    let noise_b =
        Normal::new(0.0, errors.noise_nt).map_err(|e| SimError::Invalid(e.to_string()))?;
    let noise_g =
        Normal::new(0.0, errors.noise_g * one_g).map_err(|e| SimError::Invalid(e.to_string()))?;
    let mut r_noise = rng(seed, stream::NOISE);
    let mut rows = Vec::with_capacity(n);
    let mut truth = Vec::with_capacity(n);
    let mut n_disturbed = 0;
    for (i, p) in plan.into_iter().enumerate() {
        let changed = p
            .hard_iron
            .map(|h| Interference::new(Vector3::from(h), interference[p.group].soft_iron));
        let interf = changed.as_ref().unwrap_or(&interference[p.group]);
        let r = reading(
            &p.attitude,
            reference,
            one_g,
            interf,
            p.disturbance_ned,
            (&noise_b, &noise_g),
            &mut r_noise,
        );
        if let Some(d_tool) = r.disturbance_tool {
            if kind[i] == OutlierKind::None {
                kind[i] = OutlierKind::Disturbed;
                offset[i] = d_tool;
            }
            n_disturbed += 1;
        }
        let g = r.g;
        let b = r.b
            + match kind[i] {
                OutlierKind::Spike | OutlierKind::Burst => offset[i],
                _ => Vector3::zeros(),
            };
        let azi_noise_only_deg = attitude(&g, &r.b_clean).ok().and_then(|a| a.azi_deg);
        rows.push(SimRow {
            group: p.group,
            station: p.station,
            sample: p.sample,
            md: p.md,
            reading: Sample::new(g, b),
        });
        truth.push(TruthRow {
            attitude: p.attitude,
            kind: kind[i],
            was_spike: was_spike[i],
            azi_noise_only_deg,
            offset_nt: offset[i].into(),
            hard_iron_nt: interf.hard_iron.into(),
        });
    }
    let n_burst_samples = kind.iter().filter(|&&k| k == OutlierKind::Burst).count();
    let n_spikes = kind.iter().filter(|&&k| k == OutlierKind::Spike).count();
    Ok(Simulation {
        groups,
        rows,
        truth,
        params: SimParams {
            seed,
            spec,
            one_g,
            groups: group_params,
            n_spikes,
            n_burst_samples,
            n_disturbed,
            true_field: *reference,
        },
    })
}
