#!/usr/bin/python3
"""report.py — report.html (self-contained) and report.md for a run, series or calibration
directory.

    /usr/bin/python3 viz/report.py DIRECTORY [--measured-curve CURVE.csv]
    (or: tabletsim report DIRECTORY [--measured-curve CURVE.csv])

A run: the setup, the results and compaction analysis (summary.json), and figures — force vs
punch position (against a press curve when given: CSV columns punch_position_mm and
upper_force_kN or force_kN), Heckel plot with its fit, bonds vs force, the F_BMax histogram, the
(r, h) maps at max compression. A calibration (calibration.json): the fitted constants with their standard errors,
the stages, and simulated against measured force at equal punch position, both curves overlaid
and the residuals. A series: the Table III-shaped comparison (series_table.md) and the same force and
bond figures over every tablet. Figures go into figures/ next to the report and are embedded in
the HTML as base64 PNGs, so report.html can be mailed alone.
"""
import argparse
import base64
import glob
import html
import json
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import calibration_plots  # noqa: E402
import plots  # noqa: E402
import rh_map  # noqa: E402

RESULT_KEYS = [
    ("max_upper_force_press_kN", "max upper punch force [kN, press-equivalent]"),
    ("max_lower_force_press_kN", "max lower punch force [kN]"),
    ("transmission_lower_over_upper", "die-wall transmission (lower / upper)"),
    ("bonds_at_max", "bonds at max compression"),
    ("bonds_final", "bonds at the end"),
    ("S_t", "tablet strength S_t (Eq. 6) [N]"),
    ("relative_density_max", "max relative density (overlap-corrected)"),
    ("heckel_yield_pressure_MPa", "Heckel yield pressure [MPa]"),
    ("heckel_r2", "Heckel fit R²"),
    ("kawakita_a", "Kawakita a"),
    ("kawakita_1_over_b_MPa", "Kawakita 1/b [MPa]"),
    ("work_loading_J", "work of compaction, loading [J]"),
    ("work_unloading_J", "elastic (unloading) work [J]"),
    ("work_net_J", "net work [J]"),
    ("plasticity", "plasticity (net / loading)"),
    ("elastic_recovery_in_die", "elastic recovery in the die"),
    ("bond_strength_mean_N", "mean bond strength F_BMax [N]"),
    ("bonds_per_particle", "bonds per particle"),
    ("reformings_per_bond_formed", "re-formings per bond formed"),
    ("first_bonds_mean_r_m", "first 10 % of bonds: mean r [m]"),
    ("first_bonds_mean_h_m", "first 10 % of bonds: mean h [m]"),
    ("ejection_force_max_N", "peak ejection force [N, press-equivalent]"),
    ("tablet_thickness_m", "ejected tablet: thickness [m]"),
    ("tablet_diameter_m", "ejected tablet: diameter [m]"),
    ("axial_recovery_after_ejection", "axial recovery after ejection (vs h_min)"),
    ("radial_recovery_after_ejection", "radial recovery after ejection (vs the die)"),
    ("bonds_broken_in_ejection", "bonds broken in the ejection"),
    ("breaking_force_N", "breaking force, mean over orientations [N, press-equivalent]"),
    ("breaking_force_sd_N", "breaking force sd over orientations [N]"),
    ("tensile_strength_MPa", "tensile strength 2F/(πDt) [MPa]"),
    ("tests_broken", "tests broken (force fell after its peak)"),
    ("fragments", "fragments per test"),
    ("wall_time_s", "wall time [s]"),
]


def fmt(v):
    if isinstance(v, float):
        return "%.4g" % v
    return str(v)


def heckel_figure(run, summary, out):
    rows = np.genfromtxt(os.path.join(run, "series.csv"), delimiter=",", names=True)
    with open(os.path.join(run, "config.resolved.toml"), "rb") as f:
        cfg = tomllib.load(f)
    area = np.pi * (0.5 * cfg["die"]["diameter"]) ** 2
    scale = cfg["output"]["force_scale"]
    k = int(np.argmax(rows["upper_force"]))
    p = rows["upper_force"][: k + 1] / scale / area / 1e6
    d = rows["relative_density"][: k + 1]
    ok = (d > 0) & (d < 1)
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    ax.plot(p[ok], np.log(1 / (1 - d[ok])), ".", ms=3, label="simulation (loading)")
    py = summary.get("heckel_yield_pressure_MPa", 0)
    if py > 0:
        x = np.linspace(0.3 * p.max(), 0.9 * p.max(), 10)
        ax.plot(x, x / py + summary["heckel_intercept"], "r-",
                label="fit 30–90 %% of P_max: P_y = %.0f MPa" % py)
    ax.set_xlabel("upper punch pressure [MPa, press-equivalent]")
    ax.set_ylabel("ln(1 / (1 − D))")
    ax.set_title("Heckel plot")
    ax.legend()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def strength_histogram(run, out):
    """F_BMax of the bonds in the last bond frame (needs VTK's Python, shipped with ParaView)."""
    frames = sorted(glob.glob(os.path.join(run, "bonds", "bonds_*.vtp")))
    if not frames:
        return None
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(frames[-1])
    reader.Update()
    cells = reader.GetOutput().GetCellData()
    strength = vtk_to_numpy(cells.GetArray("F_BMax"))
    live = vtk_to_numpy(cells.GetArray("broken")) == 0
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    ax.hist(1e3 * strength[live], bins=40, color="#b5482a")
    ax.set_xlabel("bond strength F_BMax [mN]")
    ax.set_ylabel("bonds")
    ax.set_title("Bond strength distribution at the end (%d bonds)" % live.sum())
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def rh_figure(run, out):
    if not os.path.exists(os.path.join(run, "rh_maps.pvd")):
        return None
    t, csv = rh_map.map_file(run, "max_compression")
    r, h, grid = rh_map.load_map(csv)
    dr = r[1] - r[0] if len(r) > 1 else 1e-4
    extent = [-1e3 * (r[-1] + dr / 2), 1e3 * (r[-1] + dr / 2), 0, 1e3 * (h[-1] + dr / 2)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True)
    for ax, name, title in zip(axes, ["mean_bond_strength", "nearest_bonds_strength"],
                               ["mean bond strength, 3-D field [mN]",
                                "nearest-bonds average (paper) [mN]"]):
        im = ax.imshow(1e3 * rh_map.mirrored(grid[name]), origin="lower", extent=extent,
                       cmap="inferno", aspect="equal")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("r [mm]")
        ax.set_ylabel("h [mm]")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle("(r, h) bond strength at max compression, t = %.1f ms (cf. Fig. 9)" % (1e3 * t))
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def md_table(rows):
    out = ["| quantity | value |", "|---|---|"]
    out += ["| %s | %s |" % (label, value) for label, value in rows]
    return "\n".join(out)


def md_to_html(md):
    """The few Markdown forms these reports use: headings, paragraphs, tables, images."""
    out, table = [], []

    def flush():
        if table:
            cells = [[c.strip() for c in line.strip("|").split("|")] for line in table]
            body = [c for c in cells if not all(set(x) <= set("-: ") for x in c)]
            out.append("<table>" + "".join(
                "<tr>" + "".join(("<th>%s</th>" if i == 0 else "<td>%s</td>") % html.escape(x)
                                 for x in row) + "</tr>" for i, row in enumerate(body)) + "</table>")
            table.clear()
    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append("<h%d>%s</h%d>" % (level, html.escape(line[level:].strip()), level))
        elif line.startswith("!["):
            alt, path = line[2:].split("](")
            with open(path.rstrip(")"), "rb") as f:
                data = base64.b64encode(f.read()).decode()
            out.append('<figure><img alt="%s" src="data:image/png;base64,%s"></figure>'
                       % (html.escape(alt), data))
        elif line.strip():
            out.append("<p>%s</p>" % html.escape(line))
    flush()
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
             "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;"
             "padding:3px 8px;text-align:left}th{background:#eee}img{max-width:100%}")
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>tabletsim report</title>"
            "<style>%s</style></head><body>%s</body></html>" % (style, "\n".join(out)))


def run_report(run, figs, measured_curve):
    summary = json.load(open(os.path.join(run, "summary.json")))
    md = ["# tabletsim report: %s" % summary.get("name", os.path.basename(run)), ""]
    md.append("Run directory `%s`. Forces are press-equivalent (simulated / force_scale)."
              % os.path.abspath(run))
    md += ["", "## Setup", ""]
    with open(os.path.join(run, "config.resolved.toml"), "rb") as f:
        cfg = tomllib.load(f)
    pellet = cfg.get("materials", {}).get("pellet", {})
    setup = [("particles", summary.get("n_particles")),
             ("die diameter [mm]", 1e3 * cfg["die"]["diameter"]),
             ("h_min [mm]", 1e3 * summary.get("h_min_m", 0)),
             ("Eq. 1: k [N/m], a [1/m], A [N], B", "%s, %s, %s, %s" % (
                 pellet.get("k"), pellet.get("a"), pellet.get("A"), pellet.get("B"))),
             ("fill height [mm]", 1e3 * summary.get("fill_height_m", 0)),
             ("packing fraction after the fill", summary.get("packing_fraction"))]
    md += [md_table([(k, fmt(v)) for k, v in setup]), "", "## Results", ""]
    md += [md_table([(label, fmt(summary[k])) for k, label in RESULT_KEYS if k in summary])]
    runs = plots.tablets(run)
    md += ["", "## Figures", ""]
    figures = [plots.force_vs_position(runs, os.path.join(figs, "force_vs_position.png")),
               heckel_figure(run, summary, os.path.join(figs, "heckel.png")),
               plots.bonds_vs_force(runs, os.path.join(figs, "bonds_vs_force.png")),
               strength_histogram(run, os.path.join(figs, "bond_strength_histogram.png")),
               rh_figure(run, os.path.join(figs, "rh_map.png")),
               plots.breaking_test(run, os.path.join(figs, "breaking_test.png"))]
    if measured_curve:
        figures.append(plots.press_curve(runs, measured_curve,
                                         os.path.join(figs, "press_curve.png")))
    md += ["![%s](%s)" % (os.path.basename(f), f) for f in figures if f]
    return md


def series_report(directory, figs, measured_curve):
    md = ["# tabletsim report: series %s" % os.path.basename(os.path.abspath(directory)), ""]
    table = os.path.join(directory, "series_table.md")
    if os.path.exists(table):
        md += ["## Table III shape", ""]
        md += [line for line in open(table).read().splitlines() if not line.startswith("# ")]
    runs = plots.tablets(directory)
    md += ["", "## Compaction analysis per tablet", "",
           "| tablet | max force [kN] | bonds | S_t [N] | Heckel P_y [MPa] | plasticity |",
           "|---|---|---|---|---|---|"]
    for label, _ in runs:
        s = json.load(open(os.path.join(directory, label, "summary.json")))
        md.append("| %s | %s | %s | %s | %s | %s |" % (
            label, fmt(s.get("max_upper_force_press_kN")), s.get("bonds_final"), fmt(s.get("S_t")),
            fmt(s.get("heckel_yield_pressure_MPa")), fmt(s.get("plasticity"))))
    md += ["", "## Figures", ""]
    measured = None
    resolved = os.path.join(directory, "config.resolved.toml")
    if os.path.exists(resolved):
        with open(resolved, "rb") as f:
            measured = tomllib.load(f).get("series", {}).get("measured_table") or None
    figures = [plots.force_vs_position(runs, os.path.join(figs, "force_vs_position.png")),
               plots.bonds_vs_force(runs, os.path.join(figs, "bonds_vs_force.png")),
               plots.breaking_vs_thickness(directory, measured,
                                           os.path.join(figs, "breaking_vs_thickness.png"))]
    if measured_curve:
        figures.append(plots.press_curve(runs, measured_curve,
                                         os.path.join(figs, "press_curve.png")))
    md += ["![%s](%s)" % (os.path.basename(f), f) for f in figures if f]
    return md


def calibration_report(directory, figs):
    j = json.load(open(os.path.join(directory, "calibration.json")))
    md = ["# tabletsim report: calibration %s" % os.path.basename(os.path.abspath(directory)), ""]
    md.append("Fitted to `%s` (%s, %d points); forces press-equivalent. `calibrated.toml` runs "
              "the case with these constants." % (j["data"]["file"], j["data"]["kind"],
                                                   j["data"]["points"]))
    md += ["", "## Fitted constants", ""]
    rows = [("constant", "value", "standard error (linearized, a lower bound)")]
    for name, value in j["fitted"].items():
        se = j.get("uncertainty", {}).get(name, {}).get("standard_error")
        rows.append((name, fmt(value), fmt(se) if se is not None else "not fixed by the data"))
    md += ["| " + " | ".join(rows[0]) + " |", "|---|---|---|"]
    md += ["| " + " | ".join(r) + " |" for r in rows[1:]]
    md += ["", "Held: " + ", ".join("%s = %s" % (k, fmt(v)) for k, v in j["held"].items()), "",
           "Residual log-rms %s over %d points (%s); %d simulations in %.0f s." % (
               fmt(j["residual_log_rms"]), j["residual_points"],
               ", ".join("%s %s" % (k, fmt(v))
                         for k, v in j["residual_log_rms_by_evidence"].items()),
               j["trials"], j["wall_time_s"]), "", "## Stages (best start)", "",
           "| evidence | constants | trials | stop | log-rms |", "|---|---|---|---|---|"]
    for st in j["stages"]:
        md.append("| %s | %s | %d | %s | %s |" % (st["evidence"], ", ".join(st["constants"]),
                                                  st["trials"], st["stop"], fmt(st["log_rms"])))
    md += ["", "## Figures", ""]
    md += ["![%s](%s)" % (os.path.basename(f), f)
           for f in calibration_plots.figures(directory, figs)]
    return md


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("directory")
    p.add_argument("--measured-curve",
                   help="press curve CSV: punch_position_mm, upper_force_kN (or force_kN)")
    a = p.parse_args()
    d = a.directory
    is_run = os.path.exists(os.path.join(d, "summary.json"))
    is_calibration = os.path.exists(os.path.join(d, "calibration.json"))
    if not is_run and not is_calibration and not glob.glob(os.path.join(d, "*", "summary.json")):
        sys.exit("report: %s is neither a run directory (summary.json), a calibration "
                 "(calibration.json) nor a series directory; "
                 "run tabletsim run or tabletsim series first" % d)
    figs = os.path.join(d, "figures")
    os.makedirs(figs, exist_ok=True)
    if is_calibration:
        md = calibration_report(d, figs)
    elif is_run:
        md = run_report(d, figs, a.measured_curve)
    else:
        md = series_report(d, figs, a.measured_curve)
    text = "\n".join(md) + "\n"
    # report.md refers to the figures by relative path; the HTML embeds them.
    with open(os.path.join(d, "report.md.tmp"), "w") as f:
        f.write(text.replace(figs + "/", "figures/"))
    os.replace(os.path.join(d, "report.md.tmp"), os.path.join(d, "report.md"))
    with open(os.path.join(d, "report.html.tmp"), "w") as f:
        f.write(md_to_html(text))
    os.replace(os.path.join(d, "report.html.tmp"), os.path.join(d, "report.html"))
    print(os.path.join(d, "report.html"))
    print(os.path.join(d, "report.md"))


if __name__ == "__main__":
    main()
