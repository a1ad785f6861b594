//! MODEL.md §7: the paper's Tables 2 and 3 (Table 1 data, n = 1, nonlinear
//! responses, mirrored deceleration), one test per row, and TORB.

mod common;
use common::*;
use crane::command::torb;
use crane::model::Params;

// Table 2 (h/W = 0.1)
#[test]
fn table2_dtau_0_24() {
    check_row(0.025, 0.24, false, [0.6544, -0.4807, 0.8958, -0.4412, 0.6218], 3.53, 3.19);
}

#[test]
fn table2_dtau_0_30() {
    check_row(0.025, 0.30, false, [0.2656, 0.1149, 0.2421, 0.1283, 0.2491], 1.71, 3.49);
}

#[test]
fn table2_dtau_0_35() {
    check_row(0.025, 0.35, false, [0.1531, 0.1904, 0.1760, 0.1954, 0.1421], 0.97, 3.74);
}

// Table 3 (smallest feasible Δτ on the 0.01 s grid)
#[test]
fn table3_h_over_w_0_1() {
    check_row(0.025, 0.24, true, [0.6544, -0.4807, 0.8958, -0.4412, 0.6218], 3.53, 3.19);
}

#[test]
fn table3_h_over_w_0_2() {
    check_row(0.05, 0.21, true, [0.7512, -0.0857, 0.0777, -0.0172, 0.7027], 1.29, 3.04);
}

#[test]
fn table3_h_over_w_0_6() {
    check_row(0.15, 0.20, true, [0.7846, 0.1289, -0.3493, 0.1993, 0.7365], 0.23, 2.99);
}

#[test]
fn table3_h_over_w_0_8() {
    check_row(0.20, 0.20, true, [0.7782, 0.0937, -0.2642, 0.1587, 0.7335], 0.25, 2.99);
}

#[test]
fn torb_maneuver_time() {
    let p = Params::default();
    let c = torb(p.distance, p.v_max, p.a_max).unwrap();
    assert_close("TORB T", c.duration(), 2.33, 0.01);
    // T = d/v_f + v_f/a_max exactly
    assert_close("TORB T exact", c.duration(), 0.6 / 0.3 + 0.3 / 0.9, 1e-12);
    assert_close("TORB x(T)", c.kinematics(c.duration()).1, p.distance, 1e-12);
}
