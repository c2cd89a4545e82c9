//! Dormand–Prince 8(5,3) ("DOP853") with its 7th-order dense output.
#![allow(clippy::needless_range_loop, clippy::excessive_precision)]

use super::common::{
    EvalFail, Tols, check_bound, check_settings, check_state, clamp_step, eval, h_min, hinit,
};
use super::stiffness::Detector;
use super::{IntegrateError, NonFiniteKind, OdeSystem, Settings, Stats, Stepper};
use std::convert::Infallible;

// Coefficients of the 8(5,3) pair of Dormand & Prince as published by Hairer with the
// code DOP853 (HNW I, section II.10; dense output of order 7 with three extra stages).
const C2: f64 = 0.526001519587677318785587544488e-01;
const C3: f64 = 0.789002279381515978178381316732e-01;
const C4: f64 = 0.118350341907227396726757197510;
const C5: f64 = 0.281649658092772603273242802490;
const C6: f64 = 0.333333333333333333333333333333;
const C7: f64 = 0.25;
const C8: f64 = 0.307692307692307692307692307692;
const C9: f64 = 0.651282051282051282051282051282;
const C10: f64 = 0.6;
const C11: f64 = 0.857142857142857142857142857142;
const C14: f64 = 0.1;
const C15: f64 = 0.2;
const C16: f64 = 0.777777777777777777777777777778;

const B1: f64 = 5.42937341165687622380535766363e-02;
const B6: f64 = 4.45031289275240888144113950566;
const B7: f64 = 1.89151789931450038304281599044;
const B8: f64 = -5.8012039600105847814672114227;
const B9: f64 = 3.1116436695781989440891606237e-01;
const B10: f64 = -1.52160949662516078556178806805e-01;
const B11: f64 = 2.01365400804030348374776537501e-01;
const B12: f64 = 4.47106157277725905176885569043e-02;

const BHH1: f64 = 0.244094488188976377952755905512;
const BHH2: f64 = 0.733846688281611857341361741547;
const BHH3: f64 = 0.220588235294117647058823529412e-01;

const ER1: f64 = 0.1312004499419488073250102996e-01;
const ER6: f64 = -0.1225156446376204440720569753e+01;
const ER7: f64 = -0.4957589496572501915214079952;
const ER8: f64 = 0.1664377182454986536961530415e+01;
const ER9: f64 = -0.3503288487499736816886487290;
const ER10: f64 = 0.3341791187130174790297318841;
const ER11: f64 = 0.8192320648511571246570742613e-01;
const ER12: f64 = -0.2235530786388629525884427845e-01;

const A21: f64 = 5.26001519587677318785587544488e-02;
const A31: f64 = 1.97250569845378994544595329183e-02;
const A32: f64 = 5.91751709536136983633785987549e-02;
const A41: f64 = 2.95875854768068491816892993775e-02;
const A43: f64 = 8.87627564304205475450678981324e-02;
const A51: f64 = 2.41365134159266685502369798665e-01;
const A53: f64 = -8.84549479328286085344864962717e-01;
const A54: f64 = 9.24834003261792003115737966543e-01;
const A61: f64 = 3.7037037037037037037037037037e-02;
const A64: f64 = 1.70828608729473871279604482173e-01;
const A65: f64 = 1.25467687566822425016691814123e-01;
const A71: f64 = 3.7109375e-02;
const A74: f64 = 1.70252211019544039314978060272e-01;
const A75: f64 = 6.02165389804559606850219397283e-02;
const A76: f64 = -1.7578125e-02;
const A81: f64 = 3.70920001185047927108779319836e-02;
const A84: f64 = 1.70383925712239993810214054705e-01;
const A85: f64 = 1.07262030446373284651809199168e-01;
const A86: f64 = -1.53194377486244017527936158236e-02;
const A87: f64 = 8.27378916381402288758473766002e-03;
const A91: f64 = 6.24110958716075717114429577812e-01;
const A94: f64 = -3.36089262944694129406857109825;
const A95: f64 = -8.68219346841726006818189891453e-01;
const A96: f64 = 2.75920996994467083049415600797e+01;
const A97: f64 = 2.01540675504778934086186788979e+01;
const A98: f64 = -4.34898841810699588477366255144e+01;
const A101: f64 = 4.77662536438264365890433908527e-01;
const A104: f64 = -2.48811461997166764192642586468;
const A105: f64 = -5.90290826836842996371446475743e-01;
const A106: f64 = 2.12300514481811942347288949897e+01;
const A107: f64 = 1.52792336328824235832596922938e+01;
const A108: f64 = -3.32882109689848629194453265587e+01;
const A109: f64 = -2.03312017085086261358222928593e-02;
const A111: f64 = -9.3714243008598732571704021658e-01;
const A114: f64 = 5.18637242884406370830023853209;
const A115: f64 = 1.09143734899672957818500254654;
const A116: f64 = -8.14978701074692612513997267357;
const A117: f64 = -1.85200656599969598641566180701e+01;
const A118: f64 = 2.27394870993505042818970056734e+01;
const A119: f64 = 2.49360555267965238987089396762;
const A1110: f64 = -3.0467644718982195003823669022;
const A121: f64 = 2.27331014751653820792359768449;
const A124: f64 = -1.05344954667372501984066689879e+01;
const A125: f64 = -2.00087205822486249909675718444;
const A126: f64 = -1.79589318631187989172765950534e+01;
const A127: f64 = 2.79488845294199600508499808837e+01;
const A128: f64 = -2.85899827713502369474065508674;
const A129: f64 = -8.87285693353062954433549289258;
const A1210: f64 = 1.23605671757943030647266201528e+01;
const A1211: f64 = 6.43392746015763530355970484046e-01;

const A141: f64 = 5.61675022830479523392909219681e-02;
const A147: f64 = 2.53500210216624811088794765333e-01;
const A148: f64 = -2.46239037470802489917441475441e-01;
const A149: f64 = -1.24191423263816360469010140626e-01;
const A1410: f64 = 1.5329179827876569731206322685e-01;
const A1411: f64 = 8.20105229563468988491666602057e-03;
const A1412: f64 = 7.56789766054569976138603589584e-03;
const A1413: f64 = -8.298e-03;
const A151: f64 = 3.18346481635021405060768473261e-02;
const A156: f64 = 2.83009096723667755288322961402e-02;
const A157: f64 = 5.35419883074385676223797384372e-02;
const A158: f64 = -5.49237485713909884646569340306e-02;
const A1511: f64 = -1.08347328697249322858509316994e-04;
const A1512: f64 = 3.82571090835658412954920192323e-04;
const A1513: f64 = -3.40465008687404560802977114492e-04;
const A1514: f64 = 1.41312443674632500278074618366e-01;
const A161: f64 = -4.28896301583791923408573538692e-01;
const A166: f64 = -4.69762141536116384314449447206;
const A167: f64 = 7.68342119606259904184240953878;
const A168: f64 = 4.06898981839711007970213554331;
const A169: f64 = 3.56727187455281109270669543021e-01;
const A1613: f64 = -1.39902416515901462129418009734e-03;
const A1614: f64 = 2.9475147891527723389556272149;
const A1615: f64 = -9.15095847217987001081870187138;

/// Dense output coefficients, one row per polynomial coefficient r5..r8, columns for
/// k1, k6, k7, k8, k9, k10, k11, k12, k13, k14, k15, k16.
const D: [[f64; 12]; 4] = [
    [
        -0.84289382761090128651353491142e+01,
        0.56671495351937776962531783590,
        -0.30689499459498916912797304727e+01,
        0.23846676565120698287728149680e+01,
        0.21170345824450282767155149946e+01,
        -0.87139158377797299206789907490,
        0.22404374302607882758541771650e+01,
        0.63157877876946881815570249290,
        -0.88990336451333310820698117400e-01,
        0.18148505520854727256656404962e+02,
        -0.91946323924783554000451984436e+01,
        -0.44360363875948939664310572000e+01,
    ],
    [
        0.10427508642579134603413151009e+02,
        0.24228349177525818288430175319e+03,
        0.16520045171727028198505394887e+03,
        -0.37454675472269020279518312152e+03,
        -0.22113666853125306036270938578e+02,
        0.77334326684722638389603898808e+01,
        -0.30674084731089398182061213626e+02,
        -0.93321305264302278729567221706e+01,
        0.15697238121770843886131091075e+02,
        -0.31139403219565177677282850411e+02,
        -0.93529243588444783865713862664e+01,
        0.35816841486394083752465898540e+02,
    ],
    [
        0.19985053242002433820987653617e+02,
        -0.38703730874935176555105901742e+03,
        -0.18917813819516756882830838328e+03,
        0.52780815920542364900561016686e+03,
        -0.11573902539959630126141871134e+02,
        0.68812326946963000169666922661e+01,
        -0.10006050966910838403183860980e+01,
        0.77771377980534432092869265740,
        -0.27782057523535084065932004339e+01,
        -0.60196695231264120758267380846e+02,
        0.84320405506677161018159903784e+02,
        0.11992291136182789328035130030e+02,
    ],
    [
        -0.25693933462703749003312586129e+02,
        -0.15418974869023643374053993627e+03,
        -0.23152937917604549567536039109e+03,
        0.35763911791061412378285349910e+03,
        0.93405324183624310003907691704e+02,
        -0.37458323136451633156875139351e+02,
        0.10409964950896230045147246184e+03,
        0.29840293426660503123344363579e+02,
        -0.43533456590011143754432175058e+02,
        0.96324553959188282948394950600e+02,
        -0.39177261675615439165231486172e+02,
        -0.14972683625798562581422125276e+03,
    ],
];
/// Stability boundary of DOP853 on the negative real axis used by the stiffness test
/// (Hairer's code DOP853).
const STABILITY_BOUNDARY: f64 = 6.1;

/// Stage indices (0-based) the columns of [`D`] refer to.
const D_STAGES: [usize; 12] = [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];

/// Stages 2..12 (index, node, coefficients on earlier stages).
/// A stage: its index, node $c_i$ and coefficients $a_{ij}$ on earlier stages.
type Stage = (usize, f64, &'static [(usize, f64)]);

const STAGES: [Stage; 11] = [
    (1, C2, &[(0, A21)]),
    (2, C3, &[(0, A31), (1, A32)]),
    (3, C4, &[(0, A41), (2, A43)]),
    (4, C5, &[(0, A51), (2, A53), (3, A54)]),
    (5, C6, &[(0, A61), (3, A64), (4, A65)]),
    (6, C7, &[(0, A71), (3, A74), (4, A75), (5, A76)]),
    (7, C8, &[(0, A81), (3, A84), (4, A85), (5, A86), (6, A87)]),
    (
        8,
        C9,
        &[(0, A91), (3, A94), (4, A95), (5, A96), (6, A97), (7, A98)],
    ),
    (
        9,
        C10,
        &[
            (0, A101),
            (3, A104),
            (4, A105),
            (5, A106),
            (6, A107),
            (7, A108),
            (8, A109),
        ],
    ),
    (
        10,
        C11,
        &[
            (0, A111),
            (3, A114),
            (4, A115),
            (5, A116),
            (6, A117),
            (7, A118),
            (8, A119),
            (9, A1110),
        ],
    ),
    (
        11,
        1.0,
        &[
            (0, A121),
            (3, A124),
            (4, A125),
            (5, A126),
            (6, A127),
            (7, A128),
            (8, A129),
            (9, A1210),
            (10, A1211),
        ],
    ),
];

/// The three extra stages of the dense output (14, 15, 16).
const DENSE_STAGES: [Stage; 3] = [
    (
        13,
        C14,
        &[
            (0, A141),
            (6, A147),
            (7, A148),
            (8, A149),
            (9, A1410),
            (10, A1411),
            (11, A1412),
            (12, A1413),
        ],
    ),
    (
        14,
        C15,
        &[
            (0, A151),
            (5, A156),
            (6, A157),
            (7, A158),
            (10, A1511),
            (11, A1512),
            (12, A1513),
            (13, A1514),
        ],
    ),
    (
        15,
        C16,
        &[
            (0, A161),
            (5, A166),
            (6, A167),
            (7, A168),
            (8, A169),
            (12, A1613),
            (13, A1614),
            (14, A1615),
        ],
    ),
];

const B: [(usize, f64); 8] = [
    (0, B1),
    (5, B6),
    (6, B7),
    (7, B8),
    (8, B9),
    (9, B10),
    (10, B11),
    (11, B12),
];
const ER: [(usize, f64); 8] = [
    (0, ER1),
    (5, ER6),
    (6, ER7),
    (7, ER8),
    (8, ER9),
    (9, ER10),
    (10, ER11),
    (11, ER12),
];

/// `out = y + h * sum_j a_j k_j` over the flat stage storage `kk` (stride `n`).
#[inline]
fn combine(y: &[f64], kk: &[f64], n: usize, h: f64, coefs: &[(usize, f64)], out: &mut [f64]) {
    out.copy_from_slice(y);
    for &(j, a) in coefs {
        let ha = h * a;
        let kj = &kk[j * n..(j + 1) * n];
        for (o, k) in out.iter_mut().zip(kj) {
            *o += ha * k;
        }
    }
}

/// Adaptive Dormand–Prince 8(5,3) ("DOP853") with 7th-order dense output.
///
/// Twelve stages per step (FSAL), an error estimate that blends the 5th- and
/// 3rd-order embedded solutions,
/// $$\mathrm{err} = |h|\\,\frac{\\|e_5\\|^2}{\sqrt{\\|e_5\\|^2 + 0.01\\,\\|e_3\\|^2}},$$
/// step-size proposal $h_\text{new} = h\\,\mathrm{clamp}(\mathrm{safety}\cdot
/// \mathrm{err}^{-1/8}, 1/3, 6)$, and a continuous extension of order 7 that costs
/// three further evaluations per accepted step (switch it off with
/// [`Dop853::with_dense_output`]; dense output then degrades to cubic Hermite).
///
/// Stiffness detection ([`Settings::stiff_detection`]): stage 12 and the FSAL evaluation
/// share the time $t + h$, so $h\lambda \approx |h|\\,\\|f(t+h, y_1) - k_{12}\\| /
/// \\|y_1 - \hat y_{12}\\|$ with $\hat y_{12}$ the argument of stage 12 (Hairer–Wanner II,
/// IV.2); a step counts as stiff when this exceeds 6.1. When the problem is declared
/// stiff the step is not taken and [`IntegrateError::Stiff`] reports the last accepted
/// point.
#[derive(Debug, Clone)]
pub struct Dop853 {
    n: usize,
    tols: Tols,
    settings: Settings,
    dense_output: bool,
    initialized: bool,
    t: f64,
    t_prev: f64,
    h_abs: f64,
    last_rejected: bool,
    attempts: usize,
    stats: Stats,
    y: Vec<f64>,
    y_new: Vec<f64>,
    ytmp: Vec<f64>,
    /// Stage derivatives k1..k16, flat with stride n.
    kk: Vec<f64>,
    cont: Vec<f64>,
    h_dense: f64,
    stiffness: Detector,
}

impl Dop853 {
    /// Builds a stepper for systems of dimension `dim`, allocating every buffer.
    pub fn new(dim: usize, settings: Settings) -> Result<Self, IntegrateError<Infallible>> {
        check_settings(&settings)?;
        let tols = Tols::new(&settings, dim)?;
        Ok(Dop853 {
            n: dim,
            tols,
            stiffness: Detector::new(settings.stiff_detection, STABILITY_BOUNDARY),
            settings,
            dense_output: true,
            initialized: false,
            t: 0.0,
            t_prev: 0.0,
            h_abs: 0.0,
            last_rejected: false,
            attempts: 0,
            stats: Stats::default(),
            y: vec![0.0; dim],
            y_new: vec![0.0; dim],
            ytmp: vec![0.0; dim],
            kk: vec![0.0; 16 * dim],
            cont: vec![0.0; 8 * dim],
            h_dense: 0.0,
        })
    }

    /// Enables (default) or disables the 7th-order dense output.
    pub fn with_dense_output(mut self, on: bool) -> Self {
        self.dense_output = on;
        self
    }

    fn start<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        check_state(t0, y0, self.n)?;
        let n = self.n;
        self.y.copy_from_slice(y0);
        self.t = t0;
        self.t_prev = t0;
        eval(
            sys,
            t0,
            &self.y,
            &mut self.kk[..n],
            &mut self.stats.rhs_evals,
        )
        .map_err(|e| e.into_error(t0, y0))?;
        self.cont.fill(0.0);
        self.cont[..n].copy_from_slice(y0);
        self.h_dense = 0.0;
        self.last_rejected = false;
        self.initialized = true;
        Ok(())
    }

    fn stage<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        h: f64,
        (idx, c, coefs): Stage,
    ) -> Result<(), EvalFail<S::Error>> {
        let n = self.n;
        combine(&self.y, &self.kk, n, h, coefs, &mut self.ytmp);
        eval(
            sys,
            self.t + c * h,
            &self.ytmp,
            &mut self.kk[idx * n..(idx + 1) * n],
            &mut self.stats.rhs_evals,
        )
    }

    fn nonfinite_error<E: std::error::Error + 'static>(
        &self,
        component: usize,
        t_eval: f64,
    ) -> IntegrateError<E> {
        IntegrateError::NonFinite {
            kind: NonFiniteKind::Derivative,
            component,
            t_eval,
            t: self.t,
            y: self.y.clone(),
        }
    }
}

impl Stepper for Dop853 {
    fn dim(&self) -> usize {
        self.n
    }

    fn name(&self) -> &'static str {
        "DOP853"
    }

    fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.stats = Stats::default();
        self.attempts = 0;
        self.h_abs = 0.0;
        self.stiffness.clear();
        self.start(sys, t0, y0)
    }

    fn reset<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.start(sys, t, y)
    }

    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_bound: f64,
    ) -> Result<(), IntegrateError<S::Error>> {
        if !self.initialized {
            return Err(IntegrateError::NotInitialized);
        }
        check_bound(t_bound)?;
        if t_bound == self.t {
            return Ok(());
        }
        let n = self.n;
        let dir = (t_bound - self.t).signum();
        let h_max = self.settings.max_step.min((t_bound - self.t).abs());
        if self.h_abs == 0.0 {
            self.h_abs = match self.settings.initial_step {
                Some(h) => h.min(h_max),
                None => {
                    let (f0, rest) = self.kk.split_at_mut(n);
                    let (y1, rest) = rest.split_at_mut(n);
                    hinit(
                        sys,
                        self.t,
                        &self.y,
                        f0,
                        dir,
                        8.0,
                        h_max,
                        &self.tols,
                        y1,
                        &mut rest[..n],
                        &mut self.stats.rhs_evals,
                    )
                    .map_err(|e| e.into_error(self.t, &self.y))?
                }
            };
        }
        let safe = self.settings.safety;
        let (facc1, facc2): (f64, f64) = (1.0 / 0.333, 1.0 / 6.0);
        let mut nonfinite: Option<(usize, f64)> = None;
        loop {
            if self.attempts >= self.settings.max_steps {
                return Err(IntegrateError::TooManySteps {
                    max_steps: self.settings.max_steps,
                    t: self.t,
                    y: self.y.clone(),
                });
            }
            let h_abs = self.h_abs.min(self.settings.max_step);
            if h_abs < h_min(self.t) {
                return Err(match nonfinite {
                    Some((c, te)) => self.nonfinite_error(c, te),
                    None => IntegrateError::StepSizeUnderflow {
                        t: self.t,
                        h: h_abs,
                        y: self.y.clone(),
                    },
                });
            }
            let (h, last) = clamp_step(self.t, h_abs, dir, t_bound);
            self.attempts += 1;
            let mut res = Ok(());
            for st in STAGES {
                res = self.stage(sys, h, st);
                if res.is_err() {
                    break;
                }
            }
            match res {
                Ok(()) => {}
                Err(EvalFail::NonFinite { component, t_eval }) => {
                    nonfinite = Some((component, t_eval));
                    self.h_abs = 0.1 * h.abs();
                    self.last_rejected = true;
                    self.stats.rejected += 1;
                    continue;
                }
                Err(e) => return Err(e.into_error(self.t, &self.y)),
            }
            // New solution and error estimate.
            let mut err = 0.0;
            let mut err2 = 0.0;
            {
                let kk = &self.kk;
                let k = |j: usize, i: usize| kk[j * n + i];
                for i in 0..n {
                    let mut bsum = 0.0;
                    for &(j, b) in &B {
                        bsum += b * k(j, i);
                    }
                    let yn = self.y[i] + h * bsum;
                    self.y_new[i] = yn;
                    let sk = self.tols.sc(i, self.y[i], yn);
                    let e5 = bsum - BHH1 * k(0, i) - BHH2 * k(8, i) - BHH3 * k(11, i);
                    err2 += (e5 / sk).powi(2);
                    let mut e3 = 0.0;
                    for &(j, c) in &ER {
                        e3 += c * k(j, i);
                    }
                    err += (e3 / sk).powi(2);
                }
            }
            let mut deno = err + 0.01 * err2;
            if deno <= 0.0 {
                deno = 1.0;
            }
            err = h.abs() * err * (1.0 / (n.max(1) as f64 * deno)).sqrt();
            if !err.is_finite() {
                self.h_abs = 0.1 * h.abs();
                self.last_rejected = true;
                self.stats.rejected += 1;
                continue;
            }
            let fac11 = err.powf(0.125);
            if err > 1.0 {
                self.h_abs = h.abs() / facc1.min(fac11 / safe);
                self.last_rejected = true;
                self.stats.rejected += 1;
                continue;
            }
            // Accepted: f at the new point (FSAL) into k13.
            {
                let t_new = self.t + h;
                let (_, k13) = self.kk.split_at_mut(12 * n);
                if let Err(e) = eval(
                    sys,
                    t_new,
                    &self.y_new,
                    &mut k13[..n],
                    &mut self.stats.rhs_evals,
                ) {
                    match e {
                        EvalFail::NonFinite { component, t_eval } => {
                            nonfinite = Some((component, t_eval));
                            self.h_abs = 0.1 * h.abs();
                            self.last_rejected = true;
                            self.stats.rejected += 1;
                            continue;
                        }
                        e => return Err(e.into_error(self.t, &self.y)),
                    }
                }
                // ytmp still holds the argument of stage 12 (node 1), kk[11] its value.
                let (k12, k13) = self.kk[11 * n..13 * n].split_at(n);
                if let Some(v) = self.stiffness.accepted(
                    h,
                    &self.tols,
                    &self.y,
                    &self.y_new,
                    k13,
                    &self.ytmp,
                    k12,
                ) {
                    return Err(v.into_error(self.name(), self.t, h, &self.y));
                }
            }
            if self.dense_output {
                let mut res = Ok(());
                for st in DENSE_STAGES {
                    res = self.stage(sys, h, st);
                    if res.is_err() {
                        break;
                    }
                }
                if let Err(e) = res {
                    return Err(e.into_error(self.t, &self.y));
                }
            }
            {
                let kk = &self.kk;
                let c = &mut self.cont;
                for i in 0..n {
                    let ydiff = self.y_new[i] - self.y[i];
                    let bspl = h * kk[i] - ydiff;
                    c[i] = self.y[i];
                    c[n + i] = ydiff;
                    c[2 * n + i] = bspl;
                    c[3 * n + i] = ydiff - h * kk[12 * n + i] - bspl;
                    for (r, drow) in D.iter().enumerate() {
                        let mut s = 0.0;
                        if self.dense_output {
                            for (d, &j) in drow.iter().zip(&D_STAGES) {
                                s += d * kk[j * n + i];
                            }
                        }
                        c[(4 + r) * n + i] = h * s;
                    }
                }
            }
            let mut h_new = h.abs() / (fac11 / safe).clamp(facc2, facc1);
            if self.last_rejected {
                h_new = h_new.min(h.abs());
            }
            self.last_rejected = false;
            self.stats.accepted += 1;
            self.h_dense = h;
            self.t_prev = self.t;
            self.t = if last { t_bound } else { self.t + h };
            std::mem::swap(&mut self.y, &mut self.y_new);
            self.kk.copy_within(12 * n..13 * n, 0);
            self.h_abs = h_new;
            return Ok(());
        }
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn h(&self) -> f64 {
        self.h_abs
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        if self.h_dense == 0.0 {
            out.copy_from_slice(&self.cont[..n]);
            return;
        }
        let s = (t - self.t_prev) / self.h_dense;
        let s1 = 1.0 - s;
        let c = &self.cont;
        for i in 0..n {
            let tmp = c[4 * n + i] + s * (c[5 * n + i] + s1 * (c[6 * n + i] + s * c[7 * n + i]));
            out[i] = c[i] + s * (c[n + i] + s1 * (c[2 * n + i] + s * (c[3 * n + i] + s1 * tmp)));
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
