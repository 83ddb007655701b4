//! `cargo xtask linearize [NAME=VALUE ...] [--out DIR]`: the turbine trimmed at its static
//! equilibrium for the given start values and linearized there (`src/model/linearize.rs`):
//! `DIR/linear_model.json` and `DIR/linear_model.mat` with the names of the states, inputs
//! and outputs, the operating point, continuous-time A, B, C, D for deviations from it (SI)
//! and A's eigenvalues. docs/linear_models.md reads the model.
//!
//! The torques are inputs: `generator_control` is external unless a start value says
//! otherwise, and the external torques start at the internal law's at the equilibrium (so
//! the operating point is the default model's), unless given. The work runs in a release
//! build of this task (the debug build re-runs itself so: the eigenvalues of a matrix of a few
//! hundred states take seconds in release and minutes in debug).

use crate::{cargo, exec, target_dir, Result};
use dual_rotor_oct::design::{self, Design};
use dual_rotor_oct::fmi::values::Values;
use dual_rotor_oct::fmi::variables::{Causality, Start, VarType, VARIABLES};
use dual_rotor_oct::model::{GeneratorControl, LinearModel, Linearization, Simulation};
use matrw::{MatFile, MatVariable, MatlabType, NumericArray};
use nalgebra::{Complex, DMatrix};
use serde_json::{json, Map, Value};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::Instant;

const HELP: &str = "usage: cargo xtask linearize [NAME=VALUE ...] [--out DIR]

Trims the turbine at the static equilibrium for the start values NAME=VALUE (any parameter or
input of the FMU; true/false for Booleans, a path for design_file) and writes the linear model
about it to DIR/linear_model.json and DIR/linear_model.mat (default DIR: target/linearize):
states, inputs, outputs, operating_point, A, B, C, D (continuous time, SI, deviations from
the operating point) and eigenvalues ([re, im] pairs).

The inputs are flow_speed, fill_fore, fill_aft, generator_torque_1, generator_torque_2,
blade_pitch_1, blade_pitch_2. generator_control is 2 (external: the torques are inputs) unless
given, the torques starting at the internal law's; with generator_control=1 the law and its lag
are in the model and the torque inputs do nothing, as in the FMU. Refused, since they have no
steady operating point or no linearization: turbulence, waves, a current profile file, an
external cable, depth_control=true (close the loop on the model instead), pump_rate > 0.

`cargo xtask linearize --report`: setup + fmu, then python/linear_models.py: the default
models (external torques, and the internal law), their modes, the paper's PI depth loop closed
on them (margins, closed-loop poles) and a small step of each input against the FMU, printed as
the Markdown of docs/linear_models.md's tables.";

/// The outputs left out of C and D: the probes sample the water at the probe inputs' points
/// and the sea's elevation and the controller's values are not of this model.
fn is_linear_output(name: &str) -> bool {
    !(name.starts_with("probe_") || name == "wave_elevation" || name.starts_with("control_"))
}

pub fn run(args: &[String]) -> Result {
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{HELP}");
        return Ok(());
    }
    if args.first().map(String::as_str) == Some("--report") {
        // setup + fmu, then the default models' modes, depth loop and steps against the FMU.
        let out = target_dir().join("linear_models");
        return crate::python_on_fmu("linear_models.py", [OsString::from("--out"), out.into()]);
    }
    if cfg!(debug_assertions) {
        return exec(
            cargo()
                .args(["run", "--release", "--quiet", "--package", "xtask", "--"])
                .arg("linearize")
                .args(args),
        );
    }
    let started = Instant::now();
    let mut out = target_dir().join("linearize");
    let mut values = Values::start();
    let mut given: Vec<String> = Vec::new();
    let mut design_file: Option<PathBuf> = None;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        if arg == "--out" {
            out = PathBuf::from(it.next().ok_or("--out needs a directory")?);
            continue;
        }
        let (name, value) = arg
            .split_once('=')
            .ok_or_else(|| format!("{arg:?} is not NAME=VALUE or --out DIR\n\n{HELP}"))?;
        let (slot, v) = VARIABLES
            .iter()
            .enumerate()
            .find(|(_, v)| v.name == name)
            .ok_or_else(|| format!("{name} is no variable of the FMU"))?;
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            return Err(format!("{name} is not a parameter or an input"));
        }
        let x = match v.ty {
            VarType::Real => value.parse::<f64>().ok(),
            VarType::Integer => value.parse::<i32>().ok().map(f64::from),
            VarType::Boolean => match value {
                "true" | "1" => Some(1.0),
                "false" | "0" => Some(0.0),
                _ => None,
            },
            VarType::String => {
                if name != "design_file" {
                    return Err(format!(
                        "{name} is refused: a linear model needs a steady current"
                    ));
                }
                design_file = (!value.is_empty()).then(|| PathBuf::from(value));
                given.push(name.to_string());
                continue;
            }
        }
        .ok_or_else(|| format!("{name}={value}: not a {:?} value", v.ty))?;
        values.set(slot, x);
        given.push(name.to_string());
    }
    let design: Option<Design> = design_file.as_deref().map(design::load).transpose()?;
    let mut parameters = values.parameters()?;
    let mut inputs = values.inputs()?;
    let is_given = |name: &str| given.iter().any(|g| g == name);
    if !is_given("generator_control") {
        parameters.generator_control = GeneratorControl::External;
    }
    let build = |parameters, inputs| -> Result<Simulation> {
        let (sim, warning) = Simulation::of_design(design.as_ref(), parameters, inputs, 0.0)?;
        match warning {
            Some(w) => Err(format!("no operating point to linearize about: {w}")),
            None => Ok(sim),
        }
    };
    if parameters.generator_control == GeneratorControl::External
        && !(is_given("generator_torque_1") || is_given("generator_torque_2"))
    {
        // The static start balances the rotors on the law; its torques hold them there.
        let mut internal = parameters.clone();
        internal.generator_control = GeneratorControl::Internal;
        let law = build(internal, inputs.clone())?.outputs();
        inputs.generator_torque_1 = law.rotors[0].generator_torque;
        inputs.generator_torque_2 = law.rotors[1].generator_torque;
    }
    let sim = build(parameters.clone(), inputs)?;
    let trimmed = started.elapsed().as_secs_f64();
    let lin = Linearization::new(&sim)?;
    let outputs: Vec<(usize, &str)> = VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == Causality::Output && v.ty == VarType::Real && is_linear_output(v.name)
        })
        .map(|(slot, v)| (slot, v.name))
        .collect();
    let pick = |o: &dual_rotor_oct::model::Outputs| {
        let mut values = Values::start();
        values.store_outputs(o);
        outputs.iter().map(|&(slot, _)| values.get(slot)).collect()
    };
    let model = lin.linearize(pick)?;
    let y0: Vec<f64> = pick(&sim.outputs());
    let linearized = started.elapsed().as_secs_f64();
    let modes = modes(&model.a, &model.states)?;
    let eigenvalues: Vec<(f64, f64)> = modes.iter().map(|m| m.eigenvalue).collect();
    let solved = started.elapsed().as_secs_f64();
    let output_names: Vec<&str> = outputs.iter().map(|&(_, n)| n).collect();

    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let json_path = out.join("linear_model.json");
    let mat_path = out.join("linear_model.mat");
    let start_values: Map<String, Value> = VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(v.causality, Causality::Parameter) && v.ty != VarType::String)
        .map(|(slot, v)| {
            (
                v.name.to_string(),
                json!(start_value(&values, slot, v.name, &parameters)),
            )
        })
        .collect();
    let residual = residual_summary(&model);
    let document = json!({
        "model": "DualRotorOCT",
        "description": "Continuous-time linear model dx/dt = A x + B u, y = C x + D u for deviations from the operating point, SI units (cargo xtask linearize; docs/linear_models.md)",
        "generator_control": match parameters.generator_control {
            GeneratorControl::Internal => "internal",
            GeneratorControl::External => "external",
            GeneratorControl::Rated => "rated",
        },
        "design_file": design_file.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
        "parameters": start_values,
        "states": model.states,
        "inputs": model.inputs,
        "outputs": output_names,
        "operating_point": {
            "states": named(&model.states, model.x0.as_slice()),
            "inputs": named(&model.inputs, model.u0.as_slice()),
            "outputs": named(&output_names, &y0),
        },
        "residual": residual,
        "A": rows(&model.a),
        "B": rows(&model.b),
        "C": rows(&model.c),
        "D": rows(&model.d),
        "eigenvalues": eigenvalues.iter().map(|&(re, im)| [re, im]).collect::<Vec<_>>(),
        "modes": modes.iter().filter(|m| m.eigenvalue.1 >= 0.0).map(mode_json).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string(&document).map_err(|e| e.to_string())?;
    std::fs::write(&json_path, text)
        .map_err(|e| format!("cannot write {}: {e}", json_path.display()))?;
    write_mat(&mat_path, &model, &output_names, &y0, &eigenvalues)?;

    let slowest = eigenvalues
        .iter()
        .map(|e| e.0)
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "{} states, {} inputs, {} outputs; generator_control {}",
        model.states.len(),
        model.inputs.len(),
        output_names.len(),
        document["generator_control"].as_str().unwrap_or_default()
    );
    println!(
        "residual at the operating point: {}",
        serde_json::to_string(&document["residual"]).unwrap_or_default()
    );
    println!("largest real part of an eigenvalue: {slowest:.3e} 1/s");
    print_modes(&modes);
    println!(
        "timings: trim {trimmed:.2} s, linearization {:.2} s, eigenvalues {:.2} s",
        linearized - trimmed,
        solved - linearized
    );
    println!("{}\n{}", json_path.display(), mat_path.display());
    Ok(())
}

/// A start value as the run used it (the generator mode as chosen here).
fn start_value(
    values: &Values,
    slot: usize,
    name: &str,
    p: &dual_rotor_oct::model::Parameters,
) -> f64 {
    if name == "generator_control" {
        return p.generator_control.value() as f64;
    }
    match VARIABLES[slot].start {
        Start::None | Start::String(_) => f64::NAN,
        _ => values.get(slot),
    }
}

fn named<S: AsRef<str>>(names: &[S], values: &[f64]) -> Map<String, Value> {
    names
        .iter()
        .zip(values)
        .map(|(n, v)| (n.as_ref().to_string(), json!(v)))
        .collect()
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// The largest |ẋ| at the operating point by group of states: what the equilibrium leaves.
fn residual_summary(model: &LinearModel) -> Map<String, Value> {
    let mut groups: Vec<(&str, f64)> = Vec::new();
    for (name, r) in model.states.iter().zip(model.residual.iter()) {
        let group = if name.starts_with("cable_node") {
            if name.ends_with("_vx") || name.ends_with("_vy") || name.ends_with("_vdown") {
                "cable_acceleration"
            } else {
                "cable_velocity"
            }
        } else if name.starts_with("wake_") {
            "wake_rate"
        } else if name.starts_with("rotor_speed") {
            "spin_acceleration"
        } else if name.starts_with("generator_torque") {
            "generator_torque_rate"
        } else if matches!(name.as_str(), "velocity_x" | "velocity_y" | "depth_rate") {
            "body_acceleration"
        } else if name.ends_with("_rate") {
            "body_angular_acceleration"
        } else {
            "body_velocity"
        };
        match groups.iter_mut().find(|(g, _)| *g == group) {
            Some((_, m)) => *m = m.max(r.abs()),
            None => groups.push((group, r.abs())),
        }
    }
    groups
        .into_iter()
        .map(|(g, m)| (g.to_string(), json!(m)))
        .collect()
}

/// A mode: its eigenvalue and the groups of states that take part in it most.
struct Mode {
    eigenvalue: (f64, f64),
    /// Participation by group, largest first, summing to 1.
    groups: Vec<(String, f64)>,
}

/// The group a state belongs to for telling the modes apart: the body's six motions (position
/// and velocity together), the cable, each rotor's spin and generator, the wakes.
fn group(state: &str) -> String {
    let body = [
        ("surge", ["x", "velocity_x"]),
        ("sway", ["y", "velocity_y"]),
        ("heave", ["depth", "depth_rate"]),
        ("roll", ["roll", "roll_rate"]),
        ("pitch", ["pitch", "pitch_rate"]),
        ("yaw", ["yaw", "yaw_rate"]),
    ];
    if let Some((g, _)) = body.iter().find(|(_, s)| s.contains(&state)) {
        return g.to_string();
    }
    if state.starts_with("cable_node") {
        return "cable".into();
    }
    if state.starts_with("wake_") {
        return "wake".into();
    }
    // rotor_speed_k and generator_torque_actual_k: rotor k.
    format!("rotor_{}", state.chars().last().unwrap_or('?'))
}

/// A's eigenvalues and modes (faer's eigendecomposition), sorted by real part, largest
/// first. A mode's participation factors |v_k·w_k| (right and left eigenvector, Pérez-Arriaga
/// et al. 1982) do not depend on the states' units; summed by group they say what moves.
fn modes(a: &DMatrix<f64>, states: &[String]) -> Result<Vec<Mode>> {
    let n = a.nrows();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let evd = faer::linalg::solvers::Eigen::new_from_real(m.as_ref())
        .map_err(|e| format!("the eigendecomposition of A failed: {e:?}"))?;
    let (s, u) = (evd.S().column_vector(), evd.U());
    let v = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
        let z = u[(i, j)];
        Complex::new(z.re, z.im)
    });
    let w = v
        .clone()
        .try_inverse()
        .ok_or("A's eigenvectors are not independent: no participation factors")?;
    let names: Vec<String> = states.iter().map(|s| group(s)).collect();
    let mut modes: Vec<Mode> = (0..n)
        .map(|k| {
            let mut groups: Vec<(String, f64)> = Vec::new();
            let mut total = 0.0;
            for i in 0..n {
                let p = (v[(i, k)] * w[(k, i)]).norm();
                total += p;
                match groups.iter_mut().find(|(g, _)| *g == names[i]) {
                    Some((_, x)) => *x += p,
                    None => groups.push((names[i].clone(), p)),
                }
            }
            for g in &mut groups {
                g.1 /= total;
            }
            groups.sort_by(|x, y| y.1.total_cmp(&x.1));
            Mode {
                eigenvalue: (s[k].re, s[k].im),
                groups,
            }
        })
        .collect();
    modes.sort_by(|x, y| {
        let (a, b) = (x.eigenvalue, y.eigenvalue);
        b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1))
    });
    Ok(modes)
}

/// A mode as JSON: eigenvalue, period and damping ratio (oscillatory) or time constant (real),
/// and its largest participations.
fn mode_json(m: &Mode) -> Value {
    let (re, im) = m.eigenvalue;
    let magnitude = re.hypot(im);
    let groups: Map<String, Value> = m
        .groups
        .iter()
        .take_while(|(_, p)| *p >= 0.05)
        .map(|(g, p)| (g.clone(), json!((p * 1000.0).round() / 1000.0)))
        .collect();
    json!({
        "eigenvalue": [re, im],
        "period": if im != 0.0 { json!(2.0 * std::f64::consts::PI / im.abs()) } else { Value::Null },
        "damping_ratio": if magnitude > 0.0 { json!(-re / magnitude) } else { Value::Null },
        "time_constant": if re != 0.0 { json!(-1.0 / re) } else { Value::Null },
        "dominant": m.groups.first().map(|g| g.0.clone()).unwrap_or_default(),
        "participation": groups,
    })
}

fn matrix(rows: usize, cols: usize, column_major: Vec<f64>) -> Result<MatVariable> {
    NumericArray::new(vec![rows, cols], MatlabType::from(column_major), None)
        .map(MatVariable::NumericArray)
        .map_err(|e| format!("{e:?}"))
}

fn names<S: AsRef<str>>(names: &[S]) -> MatVariable {
    MatVariable::from(
        names
            .iter()
            .map(|n| MatVariable::from(n.as_ref()))
            .collect::<Vec<_>>(),
    )
}

/// The same model as a MAT-file (version 7, uncompressed): A, B, C, D, x0, u0, y0, the names as
/// cell arrays of strings, and the eigenvalues as an n × 2 matrix of [re, im].
fn write_mat(
    path: &Path,
    m: &LinearModel,
    outputs: &[&str],
    y0: &[f64],
    eigenvalues: &[(f64, f64)],
) -> Result {
    let mut file = MatFile::new();
    for (name, x) in [("A", &m.a), ("B", &m.b), ("C", &m.c), ("D", &m.d)] {
        file.insert(name, matrix(x.nrows(), x.ncols(), x.as_slice().to_vec())?);
    }
    file.insert("x0", matrix(m.x0.len(), 1, m.x0.as_slice().to_vec())?);
    file.insert("u0", matrix(m.u0.len(), 1, m.u0.as_slice().to_vec())?);
    file.insert("y0", matrix(y0.len(), 1, y0.to_vec())?);
    let mut e: Vec<f64> = eigenvalues.iter().map(|e| e.0).collect();
    e.extend(eigenvalues.iter().map(|e| e.1));
    file.insert("eigenvalues", matrix(eigenvalues.len(), 2, e)?);
    file.insert("states", names(&m.states));
    file.insert("inputs", names(&m.inputs));
    file.insert("outputs", names(outputs));
    let shown = path.display().to_string();
    matrw::save_matfile_v7(&shown, file, false).map_err(|e| format!("cannot write {shown}: {e:?}"))
}

/// The modes an engineer looks for first: every one not of the wakes alone, and of the wakes'
/// the range; oscillatory ones once (the upper half-plane's).
fn print_modes(modes: &[Mode]) {
    println!(
        "{:>10} {:>10} {:>9} {:>8} {:>9}  participation",
        "re 1/s", "im rad/s", "period s", "damping", "tau s"
    );
    let mut wake = (0usize, f64::INFINITY, f64::NEG_INFINITY);
    for m in modes.iter().filter(|m| m.eigenvalue.1 >= 0.0) {
        let (re, im) = m.eigenvalue;
        if m.groups[0].0 == "wake" && m.groups[0].1 > 0.9 {
            wake = (wake.0 + 1, wake.1.min(re), wake.2.max(re));
            continue;
        }
        let period = if im > 0.0 {
            format!("{:.2}", 2.0 * std::f64::consts::PI / im)
        } else {
            "-".into()
        };
        let parts: Vec<String> = m
            .groups
            .iter()
            .take_while(|(_, p)| *p >= 0.05)
            .map(|(g, p)| format!("{g} {:.0}%", 100.0 * p))
            .collect();
        println!(
            "{re:>10.4} {im:>10.4} {period:>9} {:>8.3} {:>9.3}  {}",
            -re / re.hypot(im),
            -1.0 / re,
            parts.join(", ")
        );
    }
    println!(
        "and {} modes of the wakes alone (over 90 %), real parts {:.3} to {:.3} 1/s",
        wake.0, wake.1, wake.2
    );
}
