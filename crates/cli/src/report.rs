//! `lpvev report RUN/`: one self-contained HTML file `RUN/report.html`
//! (no external resources: the SVG figures are embedded inline) with the
//! design (recipe, γ*, vertex gains, scheduling), its certificate, the
//! run's metrics and every figure of the folder.  Works on the folders of
//! `simulate`, `replay` and `campaign`.

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use serde_json::Value;

use crate::design_file::{AnyDesign, BicycleDesign, DetailedDesign};
use crate::error::CliError;
use crate::output_dir::{add_to_manifest, FileKind, Guard};

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn read_json(path: &Path) -> Result<Option<Value>, CliError> {
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| CliError::Parse {
            path: path.to_path_buf(),
            message: format!("not valid JSON: {e}"),
        })
}

fn table(html: &mut String, v: &Value) {
    html.push_str("<table><tr><th>key</th><th>value</th></tr>\n");
    if let Value::Object(m) = v {
        for (k, x) in m {
            let shown = match x {
                Value::Number(n) => n
                    .as_f64()
                    .map_or_else(|| n.to_string(), |f| format!("{f:.6e}")),
                other => other.to_string(),
            };
            let _ = writeln!(
                html,
                "<tr><td><code>{}</code></td><td>{}</td></tr>",
                escape(k),
                escape(&shown)
            );
        }
    }
    html.push_str("</table>\n");
}

fn matrix(m: &[Vec<f64>]) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|r| {
            r.iter()
                .map(|x| format!("{x:+.6e}"))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    format!("[{}]", rows.join("; "))
}

/// The report of a run folder.
pub fn render(run: &Path) -> Result<String, CliError> {
    if !run.is_dir() {
        return Err(CliError::Input {
            path: run.to_path_buf(),
            message:
                "not a run folder (expected the output folder of simulate, replay or campaign)"
                    .into(),
        });
    }
    let design_path = run.join("design.json");
    let (design, book) = if design_path.exists() {
        match AnyDesign::read(&design_path)? {
            AnyDesign::Bicycle(d) => (Some(*d), None),
            AnyDesign::Detailed(b) => (None, Some(*b)),
        }
    } else {
        (None, None)
    };
    let meta = read_json(&run.join("run.json"))?;
    let metrics = read_json(&run.join("metrics.json"))?;
    let summary = read_json(&run.join("summary.json"))?;
    if design.is_none() && book.is_none() && metrics.is_none() && summary.is_none() {
        let message = if run.join("index.md").is_file() && run.join("index.html").is_file() {
            "holds none of design.json, metrics.json, summary.json: it is a `reproduce` folder, \
             whose HTML report is its index.html (written by reproduce)"
        } else {
            "holds none of design.json, metrics.json, summary.json (report takes a folder of simulate, replay or campaign)"
        };
        return Err(CliError::Input {
            path: run.to_path_buf(),
            message: message.into(),
        });
    }
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"generator\" content=\"lpvev\"><title>lpvev report</title>\n<style>\
         body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}\
         table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}\
         .pass{color:#070;font-weight:bold}.fail{color:#b00;font-weight:bold}svg{max-width:100%;height:auto}\
         </style></head><body>\n<h1>lpvev report</h1>\n",
    );
    if let Some(m) = &meta {
        html.push_str("<h2>Run</h2>\n");
        table(&mut html, m);
    }
    if let Some(d) = &design {
        design_section(&mut html, d);
    }
    if let Some(d) = &book {
        recipe_design_section(&mut html, d);
    }
    if let Some(m) = &metrics {
        html.push_str("<h2>Metrics</h2>\n");
        table(&mut html, m);
    }
    if let Some(s) = &summary {
        html.push_str("<h2>Campaign summary</h2>\n");
        table(&mut html, s);
    }
    figures(&mut html, run)?;
    html.push_str("</body></html>\n");
    Ok(html)
}

/// The design and certificate sections of a chapter-1 design file.
fn design_section(html: &mut String, d: &BicycleDesign) {
    let c = &d.certificate;
    let _ = write!(
        html,
        "<h2>Design</h2>\n<p>{} (recipe <code>{}</code>), {} vertices, scheduled on v<sub>x</sub> ∈ [{}, {}] m/s \
         with the {:?} polytope; vehicle <code>{}</code> (m = {} kg, I<sub>z</sub> = {} kg·m², l<sub>f</sub> = {} m, \
         l<sub>r</sub> = {} m, C<sub>f</sub> = {:.1} N/rad, C<sub>r</sub> = {:.1} N/rad).</p>\n\
         <p>γ* = <b>{:.6}</b></p>\n<table><tr><th>vertex</th><th>gain</th></tr>\n",
        escape(&d.theorem),
        escape(&d.recipe),
        d.nv(),
        d.scheduling.v_min_mps,
        d.scheduling.v_max_mps,
        d.scheduling.polytope,
        escape(&d.data.vehicle.preset),
        d.data.vehicle.m,
        d.data.vehicle.iz,
        d.data.vehicle.lf,
        d.data.vehicle.lr,
        d.data.vehicle.cf,
        d.data.vehicle.cr,
        d.gamma
    );
    for (j, g) in d.data.gains.iter().enumerate() {
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td><code>{}</code></td></tr>",
            j + 1,
            matrix(g)
        );
    }
    html.push_str("</table>\n<h2>Certificate</h2>\n");
    let verdict = |ok: bool| {
        if ok {
            "<span class=\"pass\">holds</span>"
        } else {
            "<span class=\"fail\">FAILS</span>"
        }
    };
    let _ = writeln!(
        html,
        "<p>Certificate: {}. {} LMI constraints, solver {} in {} iterations, tightest strict margin {:.3e}; \
         {} frozen loops on the grid and at the vertices, worst spectral abscissa {:.4e} 1/s, worst {} {:.6} ≤ γ*.</p>",
        verdict(c.holds),
        c.lmi_constraints,
        escape(&c.solver_status),
        c.solver_iterations.unwrap_or(0),
        c.lmi_margin,
        c.grid_points,
        c.grid_worst_spectral_abscissa.unwrap_or(f64::NAN),
        match c.band_radps {
            Some(w) => format!("band peak on [0, {w:.4}] rad/s"),
            None => "H∞".into(),
        },
        c.grid_worst_hinf.unwrap_or(f64::NAN)
    );
    if let (Some([centre, radius]), Some(excess)) = (c.disk, c.worst_disk_excess) {
        let _ = writeln!(
            html,
            "<p>Pole disk |s − ({centre})| &lt; {radius} 1/s: worst excess {excess:.4e} (&lt; 0: every frozen pole inside).</p>"
        );
    }
    if let Some(r) = &c.robustness {
        let _ = writeln!(
            html,
            "<p>Robustness check (frozen, ±{:.0} % cornering stiffness, ±{:.0} % mass): {} on {} systems, \
             worst spectral abscissa {:.4e} 1/s, worst H∞ {:.6}.</p>",
            100.0 * r.uncertainty.cornering_stiffness,
            100.0 * r.uncertainty.mass,
            verdict(r.holds),
            r.points,
            r.worst_spectral_abscissa,
            r.worst_hinf
        );
    }
}

/// The design and certificate sections of a book-recipe design file.
fn recipe_design_section(html: &mut String, d: &DetailedDesign) {
    let c = &d.certificate;
    let _ = write!(
        html,
        "<h2>Design</h2>\n<p>{} (recipe <code>{}</code>), scheduling: {}; v<sub>x</sub> ∈ [{}, {}] m/s.</p>\n\
         <p>γ* = <b>{:.6}</b>{}</p>\n<p>Gains: {}.</p>\n<table><tr><th>vertex</th><th>gain</th></tr>\n",
        escape(&d.theorem),
        escape(&d.recipe),
        escape(&d.scheduling.map),
        d.scheduling.v_min_mps,
        d.scheduling.v_max_mps,
        d.gamma,
        d.beta.map(|b| format!(", β* = <b>{b:.6}</b>")).unwrap_or_default(),
        escape(&d.data.gains_meaning),
    );
    for (j, g) in d.data.gains.iter().enumerate() {
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td><code>{}</code></td></tr>",
            j + 1,
            matrix(g)
        );
    }
    let _ = writeln!(
        html,
        "</table>\n<h2>Certificate</h2>\n<p>Certificate: {}. {} LMI constraints, solver {}, tightest strict margin {:.3e}; \
         {} frozen-parameter checks: {}.</p>",
        if c.holds {
            "<span class=\"pass\">holds</span>"
        } else {
            "<span class=\"fail\">FAILS</span>"
        },
        c.lmi_constraints,
        escape(&c.solver_status),
        c.lmi_margin,
        c.grid_points,
        escape(&c.grid_summary)
    );
}

/// The section of the folder's SVG figures, inlined in name order (none
/// when the folder holds no figure).
fn figures(html: &mut String, run: &Path) -> Result<(), CliError> {
    let mut svgs: Vec<_> = std::fs::read_dir(run)
        .map_err(|source| CliError::Read {
            path: run.to_path_buf(),
            source,
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    svgs.sort();
    if !svgs.is_empty() {
        html.push_str("<h2>Figures</h2>\n");
    }
    for p in svgs {
        let svg = std::fs::read_to_string(&p).map_err(|source| CliError::Read {
            path: p.clone(),
            source,
        })?;
        let body = svg.find("<svg").map_or(svg.as_str(), |k| &svg[k..]);
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let _ = writeln!(
            html,
            "<figure>{body}<figcaption>{}</figcaption></figure>",
            escape(&name)
        );
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(run: &Path, json: bool, quiet: bool) -> Result<ExitCode, CliError> {
    let html = render(run)?;
    // `report.html` is the one output written into a folder that is read:
    // an lpvev output folder, which then lists the page in its manifest.
    let out = run.join("report.html");
    let guard = Guard::new(&out, &[])?;
    guard.check_file(FileKind::Html)?;
    add_to_manifest(run, "report.html")?;
    guard.write_file(FileKind::Html, html.as_bytes())?;
    if json {
        println!(
            "{}",
            serde_json::json!({ "report": out.display().to_string() })
        );
    } else if !quiet {
        println!("report written to {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}
