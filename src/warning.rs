//! The warnings a group's correction raises (typed; rendered as sentences).

use crate::MsaTerm;
use magfix_fit::lm::Termination;
use magfix_fit::msa::Estimability;

use std::fmt;

/// A condition of a group's correction a user should know about. Displayed
/// (and serialized in the summary's `warnings` array) as a sentence.
///
/// ```
/// use magfix::Warning;
/// let w = Warning::StationsExcluded { n: 3 };
/// assert_eq!(w.to_string(), "3 station(s) excluded from the MSA solve as outliers (B-total/dip residuals)");
/// assert_eq!(serde_json::to_string(&w).unwrap(), format!("\"{w}\""));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// The paper's method without an external reference: ΔBz was fitted
    /// against the data's own mean field.
    SelfReferencedAxial,
    /// An MSA term is poorly conditioned or not estimable.
    MsaTerm {
        /// The term.
        name: MsaTerm,
        /// Why it is not [`Estimability::Yes`].
        estimable: Estimability,
    },
    /// A term of the MSA reference correction is prior-dominated (or the
    /// solve singular).
    ReferenceTerm {
        /// ΔF or ΔD (`delta_total_nt` or `delta_dip_deg` in the text).
        name: magfix_fit::msa::ReferenceTerm,
        /// Why it is not [`Estimability::Yes`].
        estimable: Estimability,
    },
    /// The axial interference changes along the group's stations (a BHA
    /// change inside one run): correct the parts as separate groups.
    AxialChange {
        /// First data row (0-based) of the first station after the change.
        first_data_row: usize,
        /// Its measured depth, when the file has one.
        md: Option<f64>,
        /// The axial bias after minus before, nT.
        shift_nt: f64,
        /// The axial bias before the change and its 1σ, nT (two-part fit).
        bz_before_nt: (f64, f64),
        /// The axial bias after the change and its 1σ, nT (two-part fit).
        bz_after_nt: (f64, f64),
        /// How much the two-part fit lowers the residual sum of squares, nT².
        delta_rss_nt2: f64,
        /// The change-point statistic √F, σ units.
        z: f64,
        /// The threshold it exceeded.
        threshold: f64,
    },
    /// This group is one run of a group split at a change of the axial
    /// interference ([`CorrectOptions::split_runs`](crate::CorrectOptions::split_runs)).
    SplitRun {
        /// The group as the input names it.
        parent: String,
        /// This run's number, 1-based, in input order.
        run: usize,
        /// How many runs the group was split into.
        of: usize,
        /// The change that starts this run (`None` for the first run): the
        /// warning the one-run fit gave.
        change: Option<Box<Warning>>,
    },
    /// Stations excluded from the MSA solve as outliers.
    StationsExcluded {
        /// How many.
        n: usize,
    },
    /// Rows where the short-collar correction is forbidden (left uncorrected).
    ShortCollarForbidden {
        /// How many.
        n: usize,
    },
    /// Rows in the short-collar caution bands.
    ShortCollarCaution {
        /// How many.
        n: usize,
    },
    /// The short-collar stations' mean χ² is not finite: no variance factor
    /// can be stated, so no row's `azi_sigma_deg` is (unscaled σ would
    /// understate the error).
    ShortCollarSigmaWithheld,
    /// The joint fit held the x–y scale: not observable at this attitude.
    /// The group's `azimuth_sigma_deg` includes the scale prior's share.
    ScaleNotObservable {
        /// The fit's conditioning figure.
        conditioning: f64,
        /// The scale prior's 1σ, a fraction ([`CorrectOptions::xy_scale_sigma`](crate::CorrectOptions::xy_scale_sigma)).
        scale_sigma: f64,
        /// The azimuth's 1σ from that prior alone, degrees (`None` when a
        /// refit at the shifted scale failed: no σ is then stated).
        sigma_deg: Option<f64>,
    },
    /// The joint fit determined the x–y scale only weakly (near the plane of
    /// the field and magnetic east: the fit's two constraints have a second
    /// root close by). The group's `azimuth_sigma_deg` includes the scale
    /// prior's share and the disagreement with the held-scale fit.
    ScaleWeaklyObservable {
        /// The fit's conditioning figure.
        conditioning: f64,
        /// The scale prior's 1σ, a fraction ([`CorrectOptions::xy_scale_sigma`](crate::CorrectOptions::xy_scale_sigma)).
        scale_sigma: f64,
        /// The azimuth's 1σ from the prior and the held-scale fit's
        /// disagreement, degrees (`None` when a refit failed).
        sigma_deg: Option<f64>,
    },
    /// The data may hold a disturbance fixed in the earth frame (a casing or
    /// other steel near the sensor): at one attitude it is absorbed by the
    /// fitted x–y scale and ΔBz exactly like isotropic soft iron, and the
    /// data cannot tell the two apart. The group's `azimuth_sigma_deg`
    /// includes the azimuth's change under the other reading (the ellipse's
    /// scale plus an external field).
    EarthFrameDisturbancePossible {
        /// The fitted x–y scale relative to the ellipse's, a fraction.
        scale_departure: f64,
        /// The scale prior's 1σ, a fraction ([`CorrectOptions::xy_scale_sigma`](crate::CorrectOptions::xy_scale_sigma)).
        scale_sigma: f64,
        /// The field the ellipse's scale leaves unexplained, nT.
        misfit_nt: f64,
        /// That reading's share of the azimuth σ, degrees.
        sigma_deg: f64,
    },
    /// The correction's own azimuth uncertainty is large against the
    /// per-sample azimuth noise.
    PoorlyConditioned {
        /// The correction's azimuth 1σ, degrees.
        sigma_deg: f64,
        /// The per-sample azimuth noise, degrees.
        noise_deg: f64,
        /// The fit's conditioning figure.
        conditioning: f64,
    },
    /// The joint fit's solver stopped before converging.
    JointNotConverged {
        /// Why it stopped.
        termination: Termination,
    },
    /// Every row of a well (md increasing down the file) points up hole:
    /// the z axis is likely reversed in the file's convention.
    EveryRowUpHole {
        /// The lowest inclination, degrees.
        min_inc_deg: f64,
    },
    /// The median dip before correction is far from the reference's: G and
    /// B are likely in different frames (or the reference is wrong).
    DipFarFromReference {
        /// Median of the readings' dip minus the reference's, degrees.
        deviation_deg: f64,
        /// The reference's dip, degrees.
        reference_dip_deg: f64,
    },
    /// This group's x–y scale is not (or only weakly) observable at its
    /// attitude, and the other groups' interference estimates agree with
    /// each other: if the run is one tool at several attitudes, fitting the
    /// groups' interference together ([`CorrectOptions::shared_interference`](crate::CorrectOptions::shared_interference))
    /// determines it.
    SharedInterferenceSuggested {
        /// The groups whose estimates agree.
        agreeing: Vec<String>,
        /// Their agreement test ([`crate::agreement_of_estimates`]).
        chi2: f64,
        /// Its degrees of freedom.
        dof: usize,
        /// Its p-value.
        p_value: f64,
    },
    /// With shared interference, the groups' own estimates do not agree
    /// with the shared one within their σ: the groups named are not one
    /// tool's, or something else (an external, earth-frame disturbance, a
    /// change of the tool between groups) moves them.
    SharedInterferenceRejected {
        /// The agreement test's χ² over all groups.
        chi2: f64,
        /// Its degrees of freedom.
        dof: usize,
        /// Its p-value (below [`crate::SHARED_AGREEMENT_ALPHA`]).
        p_value: f64,
        /// The groups whose own terms reject it (empty: no single group
        /// stands out).
        groups: Vec<String>,
    },
    /// With shared interference: this group's own fit rejects the
    /// interference the groups share (its term of the agreement test), as a
    /// field fixed in the earth frame at this bearing (a casing on a stand
    /// next to the sensor) or a change of the tool would. Where the other
    /// groups agree among themselves the group is left out of the shared
    /// fit and corrected with theirs. Its `azimuth_sigma_deg` includes the
    /// field the shared correction leaves unexplained: the part the
    /// reference sees (`misfit_nt`) sets the scale of the component along
    /// magnetic east, which neither |B| nor the dip sees and which turns
    /// the azimuth; estimated from two seen components, that scale makes
    /// the east component's share Student-t (2 dof), and `sigma_deg` is
    /// 3.308 × `(misfit / √2) / Bh`, so that 3σ covers 99 % of randomly
    /// oriented fields.
    ExternalDisturbance {
        /// The group's term of the agreement test.
        chi2: f64,
        /// Its degrees of freedom.
        dof: usize,
        /// Its p-value (below [`crate::SHARED_AGREEMENT_ALPHA`]).
        p_value: f64,
        /// `true` when the group was left out of the shared fit.
        excluded: bool,
        /// The field the shared correction leaves unexplained on the
        /// group's inliers, nT.
        misfit_nt: f64,
        /// Its share of the azimuth σ, degrees.
        sigma_deg: f64,
    },
}

/// An option of [`CorrectOptions`](crate::CorrectOptions) a warning
/// names, as data: each front end spells it its own way (the command
/// line's flag, the Python keyword) when it renders the warning
/// ([`Warning::text`]).
///
/// ```
/// use magfix::OptionName;
/// assert_eq!(OptionName::SplitRuns.field(), "split_runs");
/// assert_eq!(OptionName::SplitRuns.flag(), "--split-runs");
/// assert!(OptionName::ALL.contains(&OptionName::SharedInterference));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum OptionName {
    /// [`CorrectOptions::split_runs`](crate::CorrectOptions::split_runs).
    SplitRuns,
    /// [`CorrectOptions::shared_interference`](crate::CorrectOptions::shared_interference).
    SharedInterference,
}

impl OptionName {
    /// Every option a warning can name.
    ///
    /// ```
    /// use magfix::OptionName;
    /// assert!(OptionName::ALL.iter().all(|o| o.flag() == format!("--{}", o.field().replace('_', "-"))));
    /// ```
    pub const ALL: [OptionName; 2] = [OptionName::SplitRuns, OptionName::SharedInterference];

    /// The option's field of [`CorrectOptions`](crate::CorrectOptions).
    ///
    /// ```
    /// assert_eq!(magfix::OptionName::SharedInterference.field(), "shared_interference");
    /// ```
    pub const fn field(self) -> &'static str {
        match self {
            OptionName::SplitRuns => "split_runs",
            OptionName::SharedInterference => "shared_interference",
        }
    }

    /// The spelling of the summary JSON's sentences and of `Display`: the
    /// `magfix` command's flag (the JSON is the command's format, and its
    /// sentences have always named the flag). Other front ends render
    /// warnings with [`Warning::text`] and their own names.
    ///
    /// ```
    /// assert_eq!(magfix::OptionName::SharedInterference.flag(), "--shared-interference");
    /// ```
    pub const fn flag(self) -> &'static str {
        match self {
            OptionName::SplitRuns => "--split-runs",
            OptionName::SharedInterference => "--shared-interference",
        }
    }
}

/// A warning's sentence with its options spelled by a front end
/// ([`Warning::text`]).
///
/// ```
/// use magfix::{OptionName, Warning};
/// let w = Warning::SplitRun { parent: "a".into(), run: 2, of: 2, change: None };
/// let spell = |o: OptionName| if o == OptionName::SplitRuns { "split_runs=True" } else { o.field() };
/// assert_eq!(w.text(&spell).to_string(), "run 2 of 2 of group 'a' (split by split_runs=True)");
/// ```
pub struct WarningText<'a> {
    warning: &'a Warning,
    name: &'a dyn Fn(OptionName) -> &'static str,
}

impl fmt::Display for WarningText<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.warning.render(f, self.name)
    }
}

impl Warning {
    /// The sentence with each option it names spelled by `name` (`Display`
    /// spells them as [`OptionName::flag`]).
    ///
    /// ```
    /// use magfix::{OptionName, Warning};
    /// let w = Warning::SplitRun { parent: "r--1".into(), run: 1, of: 2, change: None };
    /// assert_eq!(w.to_string(), "run 1 of 2 of group 'r--1' (split by --split-runs)");
    /// assert_eq!(w.text(&|o| o.field()).to_string(), "run 1 of 2 of group 'r--1' (split by split_runs)");
    /// assert_eq!(w.options(), [OptionName::SplitRuns]);
    /// ```
    pub fn text<'a>(&'a self, name: &'a dyn Fn(OptionName) -> &'static str) -> WarningText<'a> {
        WarningText {
            warning: self,
            name,
        }
    }

    /// The options the sentence names, in order, each once.
    ///
    /// ```
    /// assert!(magfix::Warning::StationsExcluded { n: 2 }.options().is_empty());
    /// ```
    pub fn options(&self) -> Vec<OptionName> {
        match self {
            Warning::AxialChange { .. } => vec![OptionName::SplitRuns],
            Warning::SplitRun { change, .. } => {
                let mut v = vec![OptionName::SplitRuns];
                for o in change.as_deref().map(Warning::options).unwrap_or_default() {
                    if !v.contains(&o) {
                        v.push(o);
                    }
                }
                v
            }
            _ => Vec::new(),
        }
    }

    /// The option the warning suggests turning on, which a front end
    /// names after the sentence (the sentence itself says what it does).
    ///
    /// ```
    /// use magfix::{OptionName, Warning};
    /// let w = Warning::SharedInterferenceSuggested { agreeing: vec!["a".into()], chi2: 1.0, dof: 3, p_value: 0.8 };
    /// assert_eq!(w.suggests(), Some(OptionName::SharedInterference));
    /// assert!(!w.to_string().contains("--"));
    /// ```
    pub fn suggests(&self) -> Option<OptionName> {
        match self {
            Warning::SharedInterferenceSuggested { .. } => Some(OptionName::SharedInterference),
            _ => None,
        }
    }

    fn render(
        &self,
        f: &mut fmt::Formatter<'_>,
        name: &dyn Fn(OptionName) -> &'static str,
    ) -> fmt::Result {
        match self {
            Warning::SelfReferencedAxial => f.write_str(
                "no external reference: ΔBz is self-referenced (the paper's mean-of-data reference); \
                 the data's varied attitudes make it observable",
            ),
            Warning::MsaTerm { name, estimable } => write!(f, "MSA term {name}: {estimable}"),
            Warning::AxialChange {
                first_data_row,
                md,
                shift_nt,
                bz_before_nt,
                bz_after_nt,
                delta_rss_nt2,
                z,
                threshold,
            } => {
                write!(f, "the axial interference changes by {shift_nt:+.0} nT at data row {first_data_row}")?;
                if let Some(md) = md {
                    write!(f, " (md {md})")?;
                }
                write!(
                    f,
                    ": bz {:.0} ± {:.0} nT before, {:.0} ± {:.0} nT after; the two-part fit lowers the \
                     residual sum of squares by {delta_rss_nt2:.3e} nT² (change-point statistic √F = \
                     {z:.1}σ > {threshold:.1}σ); a BHA change inside one group? {} corrects \
                     the parts as separate groups (or give the file a group column)",
                    bz_before_nt.0,
                    bz_before_nt.1,
                    bz_after_nt.0,
                    bz_after_nt.1,
                    name(OptionName::SplitRuns)
                )
            }
            Warning::SplitRun {
                parent,
                run,
                of,
                change,
            } => {
                write!(
                    f,
                    "run {run} of {of} of group '{parent}' (split by {})",
                    name(OptionName::SplitRuns)
                )?;
                match change.as_deref() {
                    Some(Warning::AxialChange {
                        first_data_row,
                        md,
                        bz_before_nt,
                        bz_after_nt,
                        z,
                        ..
                    }) => {
                        write!(f, ", from data row {first_data_row}")?;
                        if let Some(md) = md {
                            write!(f, " (md {md})")?;
                        }
                        write!(
                            f,
                            ", where the one-run fit found the axial bias changing from {:.0} ± {:.0} \
                             to {:.0} ± {:.0} nT (√F = {z:.1}σ)",
                            bz_before_nt.0, bz_before_nt.1, bz_after_nt.0, bz_after_nt.1
                        )
                    }
                    Some(other) => write!(f, ", after: {}", other.text(name)),
                    None => Ok(()),
                }
            }
            Warning::ReferenceTerm { name, estimable } => {
                write!(f, "MSA reference correction {name}: {estimable}")
            }
            Warning::StationsExcluded { n } => write!(
                f,
                "{n} station(s) excluded from the MSA solve as outliers (B-total/dip residuals)"
            ),
            Warning::ShortCollarForbidden { n } => write!(
                f,
                "{n} row(s) at magnetic azimuths 70–110° or 250–290°: short-collar correction \
                 forbidden there (operating guidance), azimuth left uncorrected"
            ),
            Warning::ShortCollarCaution { n } => write!(
                f,
                "{n} row(s) in the short-collar caution bands (60–70°, 110–120°, 240–250°, 290–300°)"
            ),
            Warning::ShortCollarSigmaWithheld => write!(
                f,
                "short-collar: the residuals' mean χ² is not finite, so no variance factor is stated and \
                 the rows' azi_sigma_deg are withheld"
            ),
            Warning::ScaleNotObservable {
                conditioning,
                scale_sigma,
                sigma_deg,
            } => {
                write!(
                    f,
                    "the x–y scale is not observable at this attitude (the tool axis lies near the plane of \
                     the field and magnetic east; conditioning {conditioning:.3}): it was held at the ellipse's value, so \
                     the azimuth keeps the paper's scale error; "
                )?;
                match sigma_deg {
                    Some(s) => write!(
                        f,
                        "with a prior of {:.1} % (1σ) on that scale it is uncertain by {s:.3}° \
                         (1σ, included in the stated azimuth σ)",
                        100.0 * scale_sigma
                    ),
                    None => write!(
                        f,
                        "a prior of {:.1} % (1σ) on that scale could not be propagated (a refit failed): \
                         no uncertainty can be stated",
                        100.0 * scale_sigma
                    ),
                }
            }
            Warning::ScaleWeaklyObservable {
                conditioning,
                scale_sigma,
                sigma_deg,
            } => {
                write!(
                    f,
                    "the x–y scale is only weakly determined at this attitude (the tool axis lies near the plane \
                     of the field and magnetic east; conditioning {conditioning:.3}), where the fit may take the \
                     wrong one of two nearby solutions; "
                )?;
                match sigma_deg {
                    Some(s) => write!(
                        f,
                        "with a prior of {:.1} % (1σ) on that scale and the held-scale fit's disagreement the \
                         azimuth is uncertain by {s:.3}° (1σ, included in the stated azimuth σ)",
                        100.0 * scale_sigma
                    ),
                    None => write!(
                        f,
                        "a prior of {:.1} % (1σ) on that scale could not be propagated (a refit failed): \
                         no uncertainty can be stated",
                        100.0 * scale_sigma
                    ),
                }
            }
            Warning::EarthFrameDisturbancePossible {
                scale_departure,
                scale_sigma,
                misfit_nt,
                sigma_deg,
            } => write!(
                f,
                "possible external (earth-frame) disturbance, e.g. steel near the sensor: at one attitude \
                 the fitted x–y scale ({:+.2} % from the ellipse's; the prior's 1σ is {:.1} %) cannot be told \
                 from a field fixed in the earth frame; read as the ellipse's scale plus such a field \
                 ({misfit_nt:.0} nT of it seen against the reference), the azimuth moves by {sigma_deg:.3}° \
                 (1σ, included in the stated azimuth σ; one attitude sees one component of such a field, \
                 and over fields of random direction 3σ covers about 80 %). The same tool rotated at \
                 several bearings and fitted as one tool tells the two apart",
                100.0 * scale_departure,
                100.0 * scale_sigma
            ),
            Warning::PoorlyConditioned {
                sigma_deg,
                noise_deg,
                conditioning,
            } => {
                write!(
                    f,
                    "poorly conditioned: the correction's own azimuth uncertainty ({sigma_deg:.4}°, 1σ) is "
                )?;
                // Samples that repeat exactly have no noise to compare with.
                let percent = 100.0 * sigma_deg / noise_deg;
                if percent.is_finite() {
                    write!(
                        f,
                        "{percent:.0} % of the per-sample azimuth noise ({noise_deg:.4}°)"
                    )?;
                } else {
                    write!(
                        f,
                        "not small against the per-sample azimuth noise, which is {noise_deg:.4}° (the \
                         samples repeat exactly)"
                    )?;
                }
                write!(
                    f,
                    "; the tool axis is near the plane of the field and magnetic east, where the x–y \
                     scale and ΔBz trade off (conditioning {conditioning:.3})"
                )
            }
            Warning::JointNotConverged { termination } => {
                write!(f, "joint fit did not converge: {termination}")
            }
            Warning::EveryRowUpHole { min_inc_deg } => write!(
                f,
                "every inclination is above 90° (lowest {min_inc_deg:.1}°) in a well whose md increases down the file: the tool points up hole at every station, which suggests the z axis (of G, or of both sensors) is reversed in the file's convention; check the tool-frame mapping against the test vector"
            ),
            Warning::SharedInterferenceSuggested {
                agreeing,
                chi2,
                dof,
                p_value,
            } => write!(
                f,
                "the other groups' interference estimates agree ({}: χ² = {chi2:.1} on {dof} dof, \
                 p = {p_value:.3}): if these groups are one tool at several attitudes, fit their \
                 interference together (shared interference), which determines the x–y scale this \
                 attitude cannot",
                agreeing.join(", ")
            ),
            Warning::SharedInterferenceRejected {
                chi2,
                dof,
                p_value,
                groups,
            } => {
                write!(
                    f,
                    "the groups' own interference estimates do not agree with the shared one \
                     (χ² = {chi2:.1} on {dof} dof, p = {p_value:.2e}): "
                )?;
                if groups.is_empty() {
                    f.write_str("no single group stands out")?;
                } else {
                    write!(f, "{} disagree(s)", groups.join(", "))?;
                }
                f.write_str(
                    "; the groups may not be one tool's, or an external (earth-frame) disturbance or \
                     a change of the tool moves them: the shared correction and its σ assume one tool",
                )
            }
            Warning::ExternalDisturbance {
                chi2,
                dof,
                p_value,
                excluded,
                misfit_nt,
                sigma_deg,
            } => {
                write!(
                    f,
                    "possible external (earth-frame) disturbance at this bearing, e.g. steel near the sensor, \
                     or a change of the tool: the group's own fit rejects the interference shared with the \
                     other groups (χ² = {chi2:.1} on {dof} dof, p = {p_value:.2e}); "
                )?;
                if *excluded {
                    f.write_str(
                        "it is left out of the shared fit and corrected with the other groups' interference; ",
                    )?;
                }
                write!(
                    f,
                    "{misfit_nt:.0} nT of field stays unexplained against the reference; its part along \
                     magnetic east, unseen by |B| and dip and of a size only the seen part suggests, gives \
                     the azimuth a 1σ of {sigma_deg:.3}° (3σ covering 99 % of field directions; included in \
                     the stated azimuth σ)"
                )
            }
            Warning::DipFarFromReference {
                deviation_deg,
                reference_dip_deg,
            } => write!(
                f,
                "the median dip before correction is {:.1}° against the reference's {reference_dip_deg:.1}° ({deviation_deg:+.1}°, more than interference explains, {FRAME_DIP_LIMIT_DEG}°): a common axis convention of G and B cannot change the dip, so G and B are in different frames here (one sensor's axis reversed, or x and y swapped for one only), or the reference is wrong",
                reference_dip_deg + deviation_deg
            ),
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.render(f, &OptionName::flag)
    }
}

/// Serialized as its sentence. A sentence that would print a number that
/// is not finite (`NaN`, `inf`) is refused (a serialization error naming
/// it) rather than written: a summary never holds one, not even as text.
/// The group names a warning quotes are the user's text, not numbers.
///
/// ```
/// use magfix::Warning;
/// let w = Warning::PoorlyConditioned { sigma_deg: 0.5, noise_deg: 0.1, conditioning: 12.0 };
/// assert!(serde_json::to_string(&w)?.starts_with("\""));
/// let w = Warning::PoorlyConditioned { sigma_deg: f64::NAN, noise_deg: 0.1, conditioning: 12.0 };
/// assert!(serde_json::to_string(&w).unwrap_err().to_string().contains("'NaN', not a finite number"));
/// // A group named `inf` is a name.
/// let w = Warning::SharedInterferenceRejected { chi2: 30.0, dof: 4, p_value: 1e-5, groups: vec!["inf".into()] };
/// assert!(serde_json::to_string(&w)?.contains("inf disagree"));
/// # Ok::<(), serde_json::Error>(())
/// ```
impl serde::Serialize for Warning {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        // The sentence with the group names blanked: a token left in it is
        // a number.
        let mut numbers = self.clone();
        match &mut numbers {
            Warning::SplitRun { parent, .. } => parent.clear(),
            Warning::SharedInterferenceSuggested { agreeing, .. } => {
                agreeing.iter_mut().for_each(String::clear)
            }
            Warning::SharedInterferenceRejected { groups, .. } => {
                groups.iter_mut().for_each(String::clear)
            }
            _ => {}
        }
        if let Some(t) = non_finite_token(&numbers.to_string()) {
            return Err(serde::ser::Error::custom(format!(
                "a warning would print '{t}', not a finite number"
            )));
        }
        s.collect_str(self)
    }
}

/// The first `NaN`, `inf` or `-inf` standing alone in `text` (no letter,
/// digit or `_` touching it), as `format!` prints a non-finite float.
fn non_finite_token(text: &str) -> Option<&str> {
    let b = text.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut first: Option<(usize, usize)> = None;
    for needle in ["NaN", "inf"] {
        let n = needle.len();
        let found = (0..b.len().saturating_sub(n - 1)).find(|&at| {
            &b[at..at + n] == needle.as_bytes()
                && (at == 0 || !word(b[at - 1]))
                && b.get(at + n).is_none_or(|&c| !word(c))
        });
        if let Some(at) = found {
            let start = if at > 0 && b[at - 1] == b'-' {
                at - 1
            } else {
                at
            };
            if first.is_none_or(|(f, _)| start < f) {
                first = Some((start, at + n));
            }
        }
    }
    first.map(|(a, e)| &text[a..e])
}

/// Serializes a value as its `Display` text (the summary JSON keeps the
/// strings it had when these states were strings); a text that would
/// print a number that is not finite is refused, as by [`Warning`]'s
/// serialization (these texts hold no user text).
pub(crate) fn as_display<T: fmt::Display, S: serde::Serializer>(
    v: &T,
    s: S,
) -> Result<S::Ok, S::Error> {
    let text = v.to_string();
    if let Some(t) = non_finite_token(&text) {
        return Err(serde::ser::Error::custom(format!(
            "'{text}' prints '{t}', not a finite number"
        )));
    }
    s.serialize_str(&text)
}

/// [`as_display`] of an optional value (`null` for `None`).
pub(crate) fn opt_as_display<T: fmt::Display, S: serde::Serializer>(
    v: &Option<T>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => as_display(v, s),
        None => s.serialize_none(),
    }
}

/// A group's median dip before correction may depart from the reference's
/// by this much (degrees) before the data are taken to betray G and B in
/// different frames: an axial hard iron of ~9 000 nT would be needed
/// (1 000 nT moves the dip by about 1°).
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method, Warning, FRAME_DIP_LIMIT_DEG};
/// use magfix::core::Reference;
/// # let (records, opts) = magfix::doc_setup::paper_rotation()?;
/// // The readings' dip is about 65°; a reference dip further away than the
/// // limit is flagged, one within it is not.
/// let flagged = |dip: f64| -> Result<bool, Box<dyn std::error::Error>> {
///     let o = CorrectOptions { method: Method::None, reference: Some(Reference::new(50_000.0, dip)?), ..opts.clone() };
///     let out = correct_group("g", &records, &o)?;
///     Ok(out.summary.warnings.iter().any(|w| matches!(w, Warning::DipFarFromReference { .. })))
/// };
/// assert!(!flagged(65.0 + FRAME_DIP_LIMIT_DEG - 2.0)?);
/// assert!(flagged(65.0 + FRAME_DIP_LIMIT_DEG + 2.0)?);
/// assert!(flagged(65.0 - FRAME_DIP_LIMIT_DEG - 2.0)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub const FRAME_DIP_LIMIT_DEG: f64 = 10.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_tokens_are_found_alone_only() {
        for (text, token) in [
            ("x NaN y", Some("NaN")),
            ("σ = -inf°", Some("-inf")),
            ("inf", Some("inf")),
            ("a NaN then -inf", Some("NaN")),
            ("a -inf then NaN", Some("-inf")),
            ("information, NaNs, infinite, _inf, inf2", None),
            ("", None),
            ("in", None),
        ] {
            assert_eq!(non_finite_token(text), token, "{text}");
        }
    }

    /// One warning of every kind, the options' ones with group names that
    /// hold `--` (a name is not a flag).
    fn samples() -> Vec<Warning> {
        let change = Warning::AxialChange {
            first_data_row: 40,
            md: Some(1200.0),
            shift_nt: 300.0,
            bz_before_nt: (100.0, 5.0),
            bz_after_nt: (400.0, 6.0),
            delta_rss_nt2: 1e6,
            z: 9.0,
            threshold: 4.0,
        };
        vec![
            Warning::SelfReferencedAxial,
            Warning::MsaTerm {
                name: MsaTerm::Bx,
                estimable: Estimability::PoorlyConditioned { why: "w".into() },
            },
            Warning::ReferenceTerm {
                name: magfix_fit::msa::ReferenceTerm::DeltaDip,
                estimable: Estimability::PoorlyConditioned { why: "w".into() },
            },
            change.clone(),
            Warning::SplitRun {
                parent: "run--a".into(),
                run: 2,
                of: 2,
                change: Some(Box::new(change)),
            },
            Warning::SplitRun {
                parent: "run--b".into(),
                run: 1,
                of: 2,
                change: Some(Box::new(Warning::StationsExcluded { n: 1 })),
            },
            Warning::StationsExcluded { n: 2 },
            Warning::ShortCollarForbidden { n: 2 },
            Warning::ShortCollarCaution { n: 2 },
            Warning::ShortCollarSigmaWithheld,
            Warning::ScaleNotObservable {
                conditioning: 0.01,
                scale_sigma: 0.03,
                sigma_deg: Some(0.2),
            },
            Warning::ScaleWeaklyObservable {
                conditioning: 0.05,
                scale_sigma: 0.03,
                sigma_deg: None,
            },
            Warning::EarthFrameDisturbancePossible {
                scale_departure: 0.02,
                scale_sigma: 0.03,
                misfit_nt: 150.0,
                sigma_deg: 0.5,
            },
            Warning::PoorlyConditioned {
                sigma_deg: 0.1,
                noise_deg: 0.05,
                conditioning: 0.02,
            },
            Warning::JointNotConverged {
                termination: Termination::MaxIterations,
            },
            Warning::EveryRowUpHole { min_inc_deg: 95.0 },
            Warning::DipFarFromReference {
                deviation_deg: 12.0,
                reference_dip_deg: 70.0,
            },
            Warning::SharedInterferenceSuggested {
                agreeing: vec!["g--1".into(), "g2".into()],
                chi2: 3.0,
                dof: 6,
                p_value: 0.8,
            },
            Warning::SharedInterferenceRejected {
                chi2: 30.0,
                dof: 6,
                p_value: 1e-4,
                groups: vec!["g--3".into()],
            },
            Warning::ExternalDisturbance {
                chi2: 30.0,
                dof: 3,
                p_value: 1e-5,
                excluded: true,
                misfit_nt: 200.0,
                sigma_deg: 1.2,
            },
        ]
    }

    /// The kind of a warning: an exhaustive match, so a new kind fails to
    /// compile until `samples` and this list hold it.
    fn kind(w: &Warning) -> usize {
        match w {
            Warning::SelfReferencedAxial => 0,
            Warning::MsaTerm { .. } => 1,
            Warning::ReferenceTerm { .. } => 2,
            Warning::AxialChange { .. } => 3,
            Warning::SplitRun { .. } => 4,
            Warning::StationsExcluded { .. } => 5,
            Warning::ShortCollarForbidden { .. } => 6,
            Warning::ShortCollarCaution { .. } => 7,
            Warning::ShortCollarSigmaWithheld => 8,
            Warning::ScaleNotObservable { .. } => 9,
            Warning::ScaleWeaklyObservable { .. } => 10,
            Warning::EarthFrameDisturbancePossible { .. } => 11,
            Warning::PoorlyConditioned { .. } => 12,
            Warning::JointNotConverged { .. } => 13,
            Warning::EveryRowUpHole { .. } => 14,
            Warning::DipFarFromReference { .. } => 15,
            Warning::SharedInterferenceSuggested { .. } => 16,
            Warning::SharedInterferenceRejected { .. } => 17,
            Warning::ExternalDisturbance { .. } => 18,
        }
    }

    fn marker(o: OptionName) -> &'static str {
        match o {
            OptionName::SplitRuns => "<SPLIT_RUNS>",
            OptionName::SharedInterference => "<SHARED_INTERFERENCE>",
        }
    }

    #[test]
    fn a_display_text_printing_a_non_finite_number_is_refused() {
        #[derive(serde::Serialize)]
        struct T {
            #[serde(serialize_with = "as_display")]
            e: Estimability,
        }
        let ok = T {
            e: Estimability::PoorlyConditioned {
                why: "variance inflation factor 97.3 > 25".into(),
            },
        };
        assert!(serde_json::to_string(&ok).is_ok());
        let bad = T {
            e: Estimability::PoorlyConditioned {
                why: format!("variance inflation factor {} > 25", f64::NAN),
            },
        };
        let e = serde_json::to_string(&bad).unwrap_err().to_string();
        assert!(e.contains("prints 'NaN', not a finite number"), "{e}");
        // Through a split run's nested change, and beside a group named NaN.
        let w = Warning::SplitRun {
            parent: "NaN".into(),
            run: 1,
            of: 2,
            change: Some(Box::new(Warning::EveryRowUpHole {
                min_inc_deg: f64::INFINITY,
            })),
        };
        assert!(serde_json::to_string(&w).is_err());
        let w = Warning::SplitRun {
            parent: "NaN".into(),
            run: 1,
            of: 2,
            change: None,
        };
        assert!(serde_json::to_string(&w).unwrap().contains("group 'NaN'"));
    }

    #[test]
    fn every_kind_is_sampled() {
        let mut kinds: Vec<usize> = samples().iter().map(kind).collect();
        kinds.sort_unstable();
        kinds.dedup();
        assert_eq!(kinds, (0..=18).collect::<Vec<_>>());
    }

    #[test]
    fn options_are_named_only_through_the_renderer() {
        let mut named = Vec::new();
        for w in samples() {
            let text = w.text(&marker).to_string();
            // No flag is written into a sentence: only the renderer's names
            // (group names here hold `--`, which are not flags).
            let without_names = ["run--a", "run--b", "g--1", "g--3"]
                .iter()
                .fold(text.clone(), |t, n| t.replace(n, ""));
            assert!(!without_names.contains("--"), "{text}");
            // The options it names are the ones `options` lists, in order.
            let mut found: Vec<(usize, OptionName)> = OptionName::ALL
                .iter()
                .flat_map(|&o| text.match_indices(marker(o)).map(move |(i, _)| (i, o)))
                .collect();
            found.sort_by_key(|&(i, _)| i);
            let mut order: Vec<OptionName> = Vec::new();
            for (_, o) in found {
                if !order.contains(&o) {
                    order.push(o);
                }
            }
            assert_eq!(order, w.options(), "{text}");
            // `Display` (the summary JSON's text) is the flag rendering.
            assert_eq!(w.to_string(), w.text(&OptionName::flag).to_string());
            named.extend(w.options());
            named.extend(w.suggests());
        }
        // Every option is named by some warning, and ALL holds every
        // option (an exhaustive match: a new one has to be numbered here).
        let index = |o: OptionName| match o {
            OptionName::SplitRuns => 0,
            OptionName::SharedInterference => 1,
        };
        let mut all: Vec<usize> = OptionName::ALL.iter().map(|&o| index(o)).collect();
        all.sort_unstable();
        assert_eq!(all, [0, 1]);
        for o in OptionName::ALL {
            assert!(named.contains(&o), "{o:?}");
        }
    }
}
