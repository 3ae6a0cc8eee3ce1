//! A tank at rest stays at rest (issue 2): water 0.5 m deep in a 0.5 m wide box, for 1 s.

use e2e::{assert_sane, run_scene};

#[test]
fn tank_at_rest_keeps_hydrostatic_pressure_and_stays_still() {
    let (s, sim, _) = run_scene("hydrostatic.toml", None, None);
    assert_sane(&s, &sim, 0.0, 0.5, 0.0);
    let h = compare::reproduce::hydrostatic_check(&sim, 0.5);
    // Tolerances from the issue: bottom pressure within 2 % of rho g H; velocity below 1 % of
    // sqrt(g H). Measured at the scene's dx = 0.02 m: +0.3 % and 0.84 %.
    assert!(
        h.bottom_pressure_error.abs() < 0.02,
        "bottom pressure {:.1} Pa against rho g H {:.1} Pa",
        h.bottom_pressure_pa,
        h.rho_g_h_pa
    );
    assert!(
        h.max_speed_m_s < 0.01 * h.sqrt_gh_m_s,
        "largest speed {:.4} m/s, 1 % of sqrt(gH) is {:.4}",
        h.max_speed_m_s,
        0.01 * h.sqrt_gh_m_s
    );
    // "linear": the RMS deviation from the fitted line is below 1 % of rho g H (measured 0.09 %;
    // one particle spacing of depth is 4 % of rho g H, so a kink of a single row would show).
    assert!(
        h.profile_nonlinearity < 0.01,
        "RMS deviation from linear {:.3} %",
        100.0 * h.profile_nonlinearity
    );
    assert!(
        s.poisson_not_converged == 0,
        "every Poisson solve reached its tolerance"
    );
}
