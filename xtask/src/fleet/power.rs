//! The thrusters' electrical power against their static thrust, from a
//! published table (`vehicles/thrusters/t200_16v_power.csv`).

use super::FleetError;

/// How a vehicle's thrust maps to the power model's table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PowerUse {
    /// Signed thrust on the table as it is (a T200: forward positive).
    Signed,
    /// |f| on the forward branch (an unspecified thruster assumed T200-like
    /// and symmetric).
    ForwardBothWays,
}

/// A thruster's electrical power against its static thrust, from a
/// published table: linear interpolation between the table's points (equal
/// thrusts merged by their mean power), the end segments extended beyond
/// them, never below 0 W.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerModel {
    thrust_n: Vec<f64>,
    power_w: Vec<f64>,
}

/// Newtons per kilogram-force.
const N_PER_KGF: f64 = 9.80665;

impl PowerModel {
    /// Reads `thrust_kgf,power_w` rows (after `#` comments and the header).
    pub fn from_csv(text: &str, file: &str) -> Result<Self, FleetError> {
        let bad = |line: usize, what: &str| FleetError::Power {
            file: file.to_owned(),
            msg: format!("line {line}: {what}"),
        };
        let mut rows: Vec<(f64, f64)> = Vec::new();
        let mut header = false;
        for (k, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !header {
                if line != "thrust_kgf,power_w" {
                    return Err(bad(k + 1, "the header must be `thrust_kgf,power_w`"));
                }
                header = true;
                continue;
            }
            let (t, p) = line
                .split_once(',')
                .ok_or_else(|| bad(k + 1, "two numbers expected"))?;
            let (t, p): (f64, f64) = (
                t.trim()
                    .parse()
                    .map_err(|_| bad(k + 1, "thrust is not a number"))?,
                p.trim()
                    .parse()
                    .map_err(|_| bad(k + 1, "power is not a number"))?,
            );
            if !(t.is_finite() && p.is_finite() && p >= 0.0) {
                return Err(bad(k + 1, "thrust must be finite and power finite and ≥ 0"));
            }
            rows.push((t * N_PER_KGF, p));
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut model = Self {
            thrust_n: Vec::new(),
            power_w: Vec::new(),
        };
        let mut k = 0;
        while k < rows.len() {
            let same = rows[k..]
                .iter()
                .take_while(|r| r.0.to_bits() == rows[k].0.to_bits())
                .count();
            let mean = rows[k..k + same].iter().map(|r| r.1).sum::<f64>() / same as f64;
            model.thrust_n.push(rows[k].0);
            model.power_w.push(mean);
            k += same;
        }
        if model.thrust_n.len() < 2 {
            return Err(FleetError::Power {
                file: file.to_owned(),
                msg: "fewer than two distinct thrusts".into(),
            });
        }
        Ok(model)
    }

    /// P(f), W, for thrust f, N.
    pub fn power_w(&self, f_n: f64) -> f64 {
        let (t, p) = (&self.thrust_n, &self.power_w);
        let n = t.len();
        // The segment [t_j, t_{j+1}] holding f, or the end one.
        let j = t.partition_point(|&x| x <= f_n).clamp(1, n - 1) - 1;
        let w = (f_n - t[j]) / (t[j + 1] - t[j]);
        (p[j] + w * (p[j + 1] - p[j])).max(0.0)
    }

    /// The power of thrust f as `how` reads the table.
    pub fn power_of(&self, f_n: f64, how: PowerUse) -> f64 {
        match how {
            PowerUse::Signed => self.power_w(f_n),
            PowerUse::ForwardBothWays => self.power_w(f_n.abs()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::T200_POWER_CSV;
    use super::*;

    /// The power table by hand: sorted, equal thrusts merged by their mean
    /// (the table's block of zeros), linear in between, the end segments
    /// extended, never below 0 W. Bad files are refused naming the line.
    #[test]
    fn val_power_model_by_hand() {
        let text =
            "# a comment\nthrust_kgf,power_w\n1.0,10.0\n0.0,0.0\n0.0,2.0\n-1.0,20.0\n2.0,30.0\n";
        let m = PowerModel::from_csv(text, "p.csv").unwrap();
        let kgf = N_PER_KGF;
        let cases = [
            (0.0, 1.0),
            (0.5 * kgf, 5.5),
            (kgf, 10.0),
            (1.5 * kgf, 20.0),
            (3.0 * kgf, 50.0),
            (-0.5 * kgf, 10.5),
            (-2.0 * kgf, 39.0),
        ];
        for (f, p) in cases {
            assert!(
                (m.power_w(f) - p).abs() < 1e-9,
                "P({f}) = {} not {p}",
                m.power_w(f)
            );
        }
        assert!((m.power_of(-kgf, PowerUse::ForwardBothWays) - 10.0).abs() < 1e-9);
        assert!((m.power_of(-kgf, PowerUse::Signed) - 20.0).abs() < 1e-9);
        for (bad, needle) in [
            ("thrust,power\n1,2\n", "line 1: the header"),
            ("thrust_kgf,power_w\n1;2\n", "line 2: two numbers"),
            ("thrust_kgf,power_w\nx,2\n", "line 2: thrust is not"),
            (
                "thrust_kgf,power_w\n1,-2\n",
                "line 2: thrust must be finite",
            ),
            ("thrust_kgf,power_w\n1,2\n1,3\n", "fewer than two"),
        ] {
            let e = PowerModel::from_csv(bad, "p.csv").unwrap_err().to_string();
            assert!(
                e.starts_with("p.csv: ") && e.contains(needle),
                "{bad:?}: {e}"
            );
        }
    }

    /// The shipped T200 table: no power at zero thrust, 381.3 W at its
    /// largest forward thrust (5.25 kgf) and 388.8 W at its largest reverse
    /// (−4.07 kgf), as published; the reverse branch costs more per newton.
    #[test]
    fn val_t200_table() {
        let text = std::fs::read_to_string(
            crate::workspace_root()
                .expect("the workspace")
                .join(T200_POWER_CSV),
        )
        .unwrap();
        let m = PowerModel::from_csv(&text, T200_POWER_CSV).unwrap();
        assert_eq!(m.power_w(0.0).to_bits(), 0.0_f64.to_bits());
        assert!((m.power_w(5.25 * N_PER_KGF) - 381.3).abs() < 1e-9);
        assert!((m.power_w(-4.07 * N_PER_KGF) - 388.8).abs() < 1e-9);
        assert!(m.power_w(-30.0) > m.power_w(30.0));
    }
}
