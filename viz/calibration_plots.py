"""calibration_plots.py — the figures of a calibration directory (tabletsim calibrate): measured
against simulated force at equal punch position (the paper's Fig. 7), both curves overlaid, and
the residuals; for a max-force table, force against thickness.

Used by report.py; reads fitted_curve.csv, simulated_curve.csv and calibration.json.
"""
import csv
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def _title(directory):
    j = json.load(open(os.path.join(directory, "calibration.json")))
    return "%s (log-rms %.3f)" % (os.path.basename(os.path.abspath(directory)),
                                  j["residual_log_rms"])


def _finish(fig, ax, xlabel, ylabel, title, out, invert=True):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if invert:
        ax.invert_xaxis()
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def figures(directory, figs):
    """The calibration's figures as PNG paths in figs/."""
    rows = _rows(os.path.join(directory, "fitted_curve.csv"))
    if rows and "thickness_mm" in rows[0]:
        return [_max_force(directory, rows, os.path.join(figs, "calibration_max_force.png"))]
    return [_equal_position(directory, rows, os.path.join(figs, "calibration_equal_position.png")),
            _overlay(directory, rows, os.path.join(figs, "calibration_curves.png")),
            _residuals(directory, rows, os.path.join(figs, "calibration_residuals.png"))]


def _equal_position(directory, rows, out):
    fig, ax = plt.subplots(figsize=(5.5, 5), constrained_layout=True)
    top = 0.0
    for branch, colour in (("loading", "tab:blue"), ("unloading", "tab:red")):
        m = [float(r["measured_upper_force_kN"]) for r in rows if r["branch"] == branch]
        s = [float(r["simulated_upper_force_kN"]) for r in rows if r["branch"] == branch]
        if m:
            ax.plot(m, s, ".", ms=3, color=colour, label="upper punch, " + branch)
            top = max(top, max(m), max(s))
    if rows and "measured_lower_force_kN" in rows[0]:
        m = [float(r["measured_lower_force_kN"]) for r in rows if r["branch"] == "loading"]
        s = [float(r["simulated_lower_force_kN"]) for r in rows if r["branch"] == "loading"]
        ax.plot(m, s, ".", ms=3, color="tab:green", label="lower punch, loading")
    ax.plot([0, top], [0, top], "k-", lw=0.8, label="simulated = measured")
    return _finish(fig, ax, "measured force [kN, press]",
                   "simulated force at the same punch position [kN, press-equivalent]",
                   _title(directory), out, invert=False)


def _overlay(directory, rows, out):
    sim = _rows(os.path.join(directory, "simulated_curve.csv"))
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    ax.plot([float(r["punch_position_mm"]) for r in sim],
            [float(r["upper_force_kN"]) for r in sim], "-", color="tab:blue", lw=1.2,
            label="simulated upper punch (press-equivalent)")
    ax.plot([float(r["punch_position_mm"]) for r in rows],
            [float(r["measured_upper_force_kN"]) for r in rows], "k.", ms=2.5,
            label="measured upper punch")
    if rows and "measured_lower_force_kN" in rows[0]:
        ax.plot([float(r["punch_position_mm"]) for r in sim],
                [float(r["lower_force_kN"]) for r in sim], "-", color="tab:green", lw=1.0,
                label="simulated lower punch")
        ax.plot([float(r["punch_position_mm"]) for r in rows],
                [float(r["measured_lower_force_kN"]) for r in rows], ".", color="0.5", ms=2.5,
                label="measured lower punch")
    return _finish(fig, ax, "punch separation [mm]", "force [kN]", _title(directory), out)


def _residuals(directory, rows, out):
    fig, ax = plt.subplots(figsize=(6.5, 3.5), constrained_layout=True)
    top = max(float(r["measured_upper_force_kN"]) for r in rows)
    for branch, colour in (("loading", "tab:blue"), ("unloading", "tab:red")):
        z, res = [], []
        for r in rows:
            m, s = float(r["measured_upper_force_kN"]), float(r["simulated_upper_force_kN"])
            if r["branch"] == branch and m >= 0.05 * top:
                z.append(float(r["punch_position_mm"]))
                res.append(math.log(max(s, 1e-3 * m) / m))
        if z:
            ax.plot(z, res, ".", ms=3, color=colour, label=branch)
    ax.axhline(0.0, color="k", lw=0.8)
    return _finish(fig, ax, "punch separation [mm]", "ln(simulated / measured) upper force",
                   "residuals at equal punch position, points above 5 % of the max force", out)


def _max_force(directory, rows, out):
    fig, ax = plt.subplots(figsize=(5.5, 4), constrained_layout=True)
    h = [float(r["thickness_mm"]) for r in rows]
    ax.plot(h, [float(r["measured_max_force_kN"]) for r in rows], "ko", label="measured")
    ax.plot(h, [float(r["simulated_max_force_kN"]) for r in rows], "s-", color="tab:blue",
            label="simulated (press-equivalent)")
    return _finish(fig, ax, "tablet thickness [mm]", "max upper punch force [kN]",
                   _title(directory), out)
