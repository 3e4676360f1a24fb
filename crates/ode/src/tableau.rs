//! Method coefficients as data (ARCHITECTURE.md, "Conventions"): one table per method, one
//! engine per family.

/// An explicit embedded Runge–Kutta pair: `a` (strictly lower triangular,
/// row-major, `stages × stages`), weights `b` of the propagated solution and
/// `e = b − b̂` of the error estimate. `fsal`: the last stage is `f(y_new)`.
#[derive(Debug)]
pub struct ExplicitTableau {
    /// Name written to `run.json`.
    pub name: &'static str,
    /// Number of stages.
    pub stages: usize,
    /// Stage coefficients.
    pub a: &'static [&'static [f64]],
    /// Solution weights.
    pub b: &'static [f64],
    /// Error weights `b − b̂`.
    pub e: &'static [f64],
    /// Order of the propagated solution.
    pub order: usize,
    /// Order of the embedded estimate (sets the controller exponent).
    pub embedded_order: usize,
    /// Last stage evaluated at the new solution.
    pub fsal: bool,
}

/// Dormand & Prince (1980) 5(4), the pair of `ode45`/`DOPRI5`.
pub const DORMAND_PRINCE_54: ExplicitTableau = ExplicitTableau {
    name: "dopri54",
    stages: 7,
    a: &[
        &[],
        &[1.0 / 5.0],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    b: &[
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    e: &[
        35.0 / 384.0 - 5179.0 / 57600.0,
        0.0,
        500.0 / 1113.0 - 7571.0 / 16695.0,
        125.0 / 192.0 - 393.0 / 640.0,
        -2187.0 / 6784.0 + 92097.0 / 339200.0,
        11.0 / 84.0 - 187.0 / 2100.0,
        -1.0 / 40.0,
    ],
    order: 5,
    embedded_order: 4,
    fsal: true,
};

/// A Rosenbrock method in the form of Hairer & Wanner (1996, §IV.7):
/// `(I/(hγ) − J) k_i = f(y + Σ_j a_ij k_j) + Σ_j (c_ij/h) k_j`,
/// `y_new = y + Σ m_i k_i`, error `Σ e_i k_i`.
#[derive(Debug)]
pub struct RosenbrockTableau {
    /// Name written to `run.json`.
    pub name: &'static str,
    /// Number of stages.
    pub stages: usize,
    /// Diagonal γ.
    pub gamma: f64,
    /// Stage coefficients `a_ij` (`j < i`).
    pub a: &'static [&'static [f64]],
    /// Coupling coefficients `c_ij` (`j < i`).
    pub c: &'static [&'static [f64]],
    /// Solution weights.
    pub m: &'static [f64],
    /// Error weights.
    pub e: &'static [f64],
    /// Order of the solution.
    pub order: usize,
    /// Order of the embedded estimate.
    pub embedded_order: usize,
}

const RODAS4_A5: [f64; 4] = [
    1.221224509226641,
    6.019134481288629,
    12.53708332932087,
    -0.6878860361058950,
];

/// RODAS4 (Hairer & Wanner 1996): L-stable, stiffly accurate, order 4(3).
pub const RODAS4: RosenbrockTableau = RosenbrockTableau {
    name: "rodas4",
    stages: 6,
    gamma: 0.25,
    a: &[
        &[],
        &[1.544],
        &[0.9466785280815826, 0.2557011698983284],
        &[3.314825187068521, 2.896124015972201, 0.9986419139977817],
        &RODAS4_A5,
        &[RODAS4_A5[0], RODAS4_A5[1], RODAS4_A5[2], RODAS4_A5[3], 1.0],
    ],
    c: &[
        &[],
        &[-5.6688],
        &[-2.430093356833875, -0.2063599157091915],
        &[-0.1073529058151375, -9.594562251023355, -20.47028614809616],
        &[
            7.496443313967647,
            -10.24680431464352,
            -33.99990352819905,
            11.70890893206160,
        ],
        &[
            8.083246795921522,
            -7.981132988064893,
            -31.52159432874371,
            16.31930543123136,
            -6.058818238834054,
        ],
    ],
    m: &[
        RODAS4_A5[0],
        RODAS4_A5[1],
        RODAS4_A5[2],
        RODAS4_A5[3],
        1.0,
        1.0,
    ],
    e: &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    order: 4,
    embedded_order: 3,
};
