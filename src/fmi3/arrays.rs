//! FMI 3.0's value references onto the variable table's: an array's value reference stands for
//! its elements, the table's consecutive variables, in index order; `time` for the instance's
//! time, which FMI 2.0 does not declare.

use crate::fmi::variables::{index_of, VarType, FMI3_ARRAYS, FMI3_TIME_VR, VARIABLES};

/// The array whose elements' value references hold `vr`: its first and its length.
fn array_of(vr: u32) -> Option<(u32, u32)> {
    FMI3_ARRAYS
        .iter()
        .copied()
        .find(|&(first, n)| (first..first + n).contains(&vr))
}

/// How many values `vr` stands for: an array's length, 1 for anything else.
pub fn values_of(vr: u32) -> usize {
    match array_of(vr) {
        Some((first, n)) if first == vr => n as usize,
        _ => 1,
    }
}

/// The table's value references that `vrs` stand for, `FMI3_TIME_VR` left in place for time.
/// Refused: an array's element other than its first (FMI 3.0 has no variable there), time
/// where `ty` is not Float64 or `writing`, and an `n_values` other than the values they hold.
pub fn expand(
    vrs: &[u32],
    n_values: usize,
    ty: VarType,
    writing: bool,
) -> Result<Vec<u32>, String> {
    let mut out = Vec::with_capacity(n_values);
    for &vr in vrs {
        if vr == FMI3_TIME_VR {
            if writing {
                return Err(format!(
                    "time (vr {vr}) is the independent variable, which fmi3DoStep advances: it cannot be set"
                ));
            }
            if ty != VarType::Real {
                return Err(format!("time (vr {vr}) is a Float64"));
            }
            out.push(vr);
            continue;
        }
        match array_of(vr) {
            Some((first, n)) if vr == first => out.extend(first..first + n),
            Some((first, _)) => {
                let name = index_of(first).map_or("?", |i| VARIABLES[i].name);
                let array = name.strip_suffix("_0").unwrap_or(name);
                return Err(format!(
                    "unknown value reference {vr}: in FMI 3.0 it is element {} of the array {array} (vr {first}), which is read and written whole",
                    vr - first
                ));
            }
            None => out.push(vr),
        }
    }
    if out.len() != n_values {
        return Err(format!(
            "nValues is {n_values}, but the value references stand for {} values",
            out.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::variables::vr;

    #[test]
    fn an_array_stands_for_its_elements_in_order() {
        let vrs = expand(&[vr::DEPTH, vr::CABLE_X_0], 12, VarType::Real, false).unwrap();
        assert_eq!(vrs[0], vr::DEPTH);
        assert_eq!(
            vrs[1..],
            (vr::CABLE_X_0..=vr::CABLE_X_10).collect::<Vec<_>>()[..]
        );
    }

    #[test]
    fn an_inner_element_time_written_and_a_wrong_count_are_refused() {
        let inner = expand(&[vr::CABLE_X_0 + 3], 1, VarType::Real, false).unwrap_err();
        assert!(inner.contains("element 3 of the array cable_x"), "{inner}");
        assert!(expand(&[FMI3_TIME_VR], 1, VarType::Real, true).is_err());
        assert!(expand(&[FMI3_TIME_VR], 1, VarType::Integer, false).is_err());
        assert!(expand(&[FMI3_TIME_VR], 1, VarType::Real, false).is_ok());
        let count = expand(&[vr::CABLE_X_0], 10, VarType::Real, false).unwrap_err();
        assert!(count.contains("stand for 11 values"), "{count}");
    }
}
