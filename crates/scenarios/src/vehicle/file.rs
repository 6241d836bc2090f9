//! The vehicle TOML file of a [`SpheroidDesign`], every number with its
//! formula in a comment (`hmauv vehicle spheroid`; it writes
//! `vehicles/hm_auv.toml`). Formatting only: the numbers are the design's.
//! Floats are written in their shortest round-trip form (`{:?}`), so the
//! file reads back to the same bits.

use crate::vehicle::spheroid::SpheroidDesign;

fn list(xs: &[f64]) -> String {
    let cells: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", cells.join(", "))
}

/// The file's text; `command` is the command line that wrote it (quoted in
/// the header).
pub fn spheroid_toml(d: &SpheroidDesign, command: &str) -> String {
    let p = &d.params;
    let [a, b] = d.semi_axes_m;
    let (len, dia, rho) = (d.spec.length_m, d.spec.diameter_m, d.spec.rho_kg_m3);
    let m = p.rigid_body.mass_kg;
    let i = &p.rigid_body.inertia_kg_m2;
    let k = &d.lamb;
    let der = &p.added_mass.derivatives;
    let lin = &p.damping.linear;
    let quad = &p.damping.quadratic;
    let [s_l, s_d, s_m] = d.scales;
    let mut s = String::new();
    s.push_str(&format!(
        "# {name}: a prolate-spheroid vehicle, written by\n\
         #   {command}\n\
         # Every number is computed from the hull's geometry by the formula in\n\
         # the comment above it (hmauv_model::from_spheroid, and\n\
         # hmauv_scenarios::design_spheroid for the thrusters) or is a stated assumption\n\
         # (the paper's Table 2 is empty). Do not edit by hand: rerun the command.\n\
         #\n\
         # Hull: prolate spheroid, L = {len:?} m (a = {a:?} m), D = {dia:?} m (b = {b:?} m),\n\
         # rho = {rho:?} kg/m^3, neutrally buoyant, CG = CB = CO.\n\n",
        name = p.vehicle.name,
    ));
    s.push_str(&format!(
        "[vehicle]\nname = {}\ndescription = {}\n\n",
        toml::Value::String(p.vehicle.name.clone()),
        toml::Value::String(p.vehicle.description.clone())
    ));
    s.push_str(&format!(
        "[rigid_body]\n\
         # m = rho (4/3) pi a b^2 = {rho:?} * {v:.7} = {m:.4} kg (neutral buoyancy)\n\
         mass_kg = {m:?}\n\
         # CG at the body origin (the body frame's origin at the centre of mass)\n\
         cg_m = {cg}\n\
         # Uniform solid spheroid: Ixx = (2/5) m b^2, Iyy = Izz = (1/5) m (a^2 + b^2)\n\
         inertia_kg_m2 = {{ ixx = {:?}, iyy = {:?}, izz = {:?}, ixy = {:?}, ixz = {:?}, iyz = {:?} }}\n\n",
        i.ixx,
        i.iyy,
        i.izz,
        i.ixy,
        i.ixz,
        i.iyz,
        v = d.volume_m3,
        cg = list(&p.rigid_body.cg_m),
    ));
    s.push_str(&format!(
        "[hydrostatics]\n\
         # Neutral buoyancy (B = W = m g) with CB = CG, so g(eta) = 0.\n\
         gravity_m_s2 = {:?}\n\n",
        p.hydrostatics.gravity_m_s2
    ));
    s.push_str(&format!(
        "[added_mass]\n\
         # Lamb's k-factors at L/D = {ld:.4}, e = sqrt(1 - (b/a)^2) = {e:.6} (Fossen 2021 sec. 8.4.2):\n\
         #   k1 = {k1:.6}, k2 = {k2:.6}, k' = {kp:.6}\n\
         # X_udot = -k1 m = {x:.6}; Y_vdot = Z_wdot = -k2 m = {y:.6};\n\
         # K_pdot = 0 (body of revolution); M_qdot = N_rdot = -k' Iyy = {q:.6}.\n\
         # Rows X Y Z K M N; columns udot vdot wdot pdot qdot rdot. M_A = -derivatives.\n\
         derivatives = [\n",
        ld = len / dia,
        e = k.eccentricity,
        k1 = k.k1,
        k2 = k.k2,
        kp = k.k_prime,
        x = der[0][0],
        y = der[1][1],
        q = der[4][4],
    ));
    for row in der {
        s.push_str(&format!("  {},\n", list(row)));
    }
    s.push_str("]\n\n");
    s.push_str(&format!(
        "[damping]\n\
         # Linear damping: a small stated assumption (the paper gives none):\n\
         # X_u = {:?}, Y_v = {:?}, Z_w = {:?} N s/m, K_p = {:?}, M_q = {:?}, N_r = {:?} N m s/rad.\n\
         linear = {}\n\
         # Quadratic, paper Eq. 11: X_u|u| = -1/2 rho A C_D.\n\
         #   surge: A = pi b^2 = {:.6} m^2, C_D = {:?} (streamlined body of revolution) -> {:.6}\n\
         #   sway/heave: A = pi a b = {:.6} m^2, C_D = {:?} (cross-flow) -> {:.6}\n\
         #   roll: skin friction, assumed {:?}\n\
         #   pitch/yaw: strip theory, -1/2 rho C_D (8/15) b a^4 = {:.6}\n\
         quadratic = {}\n\n",
        lin[0],
        lin[1],
        lin[2],
        lin[3],
        lin[4],
        lin[5],
        list(lin),
        d.areas_m2[0],
        d.spec.cd_axial,
        quad[0],
        d.areas_m2[1],
        d.spec.cd_crossflow,
        quad[1],
        quad[3],
        quad[4],
        list(quad),
    ));
    let t0 = &d.thrusters[0];
    s.push_str(&format!(
        "# [[thrusters.thruster]]: parsed and validated by hmauv-alloc (crates/alloc/src/layout/file.rs).\n\
         # Stated assumptions (the paper gives no thruster geometry or limits):\n\
         # right (1) and left (2) hull thrusters tilt about body y (force in the x-z plane:\n\
         # tilt 0 pushes forward, +pi/2 down), the tail thruster (3) tilts about body x\n\
         # (force in the y-z plane: tilt 0 to starboard, +pi/2 down); tilt angle\n\
         # alpha = atan2(f_b, f_a) with (f_a, f_b) = (f_x, f_z) for the sides and (f_y, f_z)\n\
         # for the tail; continuous 360-degree tilt (no tilt_range_rad key).\n\
         # The 1.0 m x 0.2 m default layout scaled to this hull: x = (0.10, -0.45) m * L/1.0 m\n\
         # (s_L = {s_l:?}), y = 0.15 m * D/0.2 m (s_D = {s_d:?}); thrust limits +-40 N scaled by\n\
         # the displaced mass, s_m = s_L s_D^2 (rho/1025) = {s_m:?}: +-{f:?} N; servo rate\n\
         # 2 pi rad/s and thrust time constant {tc:?} s.\n",
        f = t0.thrust_max_n,
        tc = t0.thrust_time_constant_s,
    ));
    for t in &d.thrusters {
        s.push_str(&format!(
            "\n[[thrusters.thruster]]\n\
             name = \"{}\"\n\
             kind = \"tilting\"\n\
             position_m = {}\n\
             tilt_axis = {}\n\
             zero_direction = {}\n\
             thrust_max_n = {:?}\n\
             thrust_min_n = {:?}\n\
             tilt_rate_max_rad_s = {:?}\n\
             thrust_time_constant_s = {:?}\n",
            t.name,
            list(&t.position_m),
            list(&t.tilt_axis),
            list(&t.zero_direction),
            t.thrust_max_n,
            t.thrust_min_n,
            t.tilt_rate_max_rad_s,
            t.thrust_time_constant_s,
        ));
    }
    s
}
