#!/usr/bin/python3
"""plots.py — the paper's compaction figures for a run or a series directory, as PNG.

    /usr/bin/python3 viz/plots.py RUN_OR_SERIES_DIR OUT_DIR [--measured TABLE1.csv]
                                  [--press-curve CURVE.csv]

Writes into OUT_DIR:
  force_vs_position.png  upper punch force against punch position for every tablet (Fig. 5)
  bonds_vs_force.png     bonds against upper punch force while loading (Fig. 8)
  sim_vs_measured.png    (series, with --measured) mean ± sd max force per thickness against the
                         measured Table I (Fig. 7)
  press_curve.png        (with --press-curve) the simulated force–position curve against a press
                         curve: CSV with columns punch_position_mm, upper_force_kN (or force_kN)
  breaking_test.png      (a run with breaking.csv) platen force against travel of each diametral
                         test, the breaking force marked
  breaking_vs_thickness.png (a series with breaking tests) breaking force per thickness, mean ± sd
                         over packings and orientations, beside the measured Table I
  punch_pressure.png     (a run) the punch faces' pressure at max compression: each punch's mean
                         over rings about the axis, and the upper punch's map of contact patches
Forces are press-equivalent (simulated / force_scale): kN for the punches as in series.csv, N for
the breaking tests.
"""
import argparse
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def tablets(directory):
    """(label, series rows) of the run itself or of every tablet of a series."""
    if os.path.exists(os.path.join(directory, "series.csv")):
        paths = [os.path.join(directory, "series.csv")]
    else:
        paths = sorted(glob.glob(os.path.join(directory, "*", "series.csv")))
    if not paths:
        sys.exit("plots.py: no series.csv in %s or its sub-directories; is it a run or series "
                 "directory of a die case?" % directory)
    out = []
    for p in paths:
        label = os.path.basename(os.path.dirname(os.path.abspath(p)))
        out.append((label, np.genfromtxt(p, delimiter=",", names=True)))
    return out


def loading(rows):
    """The rows up to the maximum upper punch force."""
    k = int(np.argmax(rows["upper_force_press"]))
    return rows[: k + 1]


def force_vs_position(runs, out):
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    for label, rows in runs:
        ax.plot(1e3 * rows["upper_punch_z"], rows["upper_force_press"], lw=1, label=label)
    ax.set_xlabel("upper punch position above the lower punch [mm]")
    ax.set_ylabel("upper punch force [kN, press-equivalent]")
    ax.invert_xaxis()
    if len(runs) <= 20:
        ax.legend(fontsize=6, ncol=2)
    ax.set_title("Force against punch position (cf. the paper's Fig. 5)")
    fig.savefig(out, dpi=120)
    return out


def bonds_vs_force(runs, out):
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    for label, rows in runs:
        up = loading(rows)
        ax.plot(up["upper_force_press"], up["bonds"], lw=1, label=label)
    ax.set_xlabel("upper punch force [kN, press-equivalent]")
    ax.set_ylabel("bonds")
    if len(runs) <= 20:
        ax.legend(fontsize=6, ncol=2)
    ax.set_title("Bonds against force while loading (cf. the paper's Fig. 8)")
    fig.savefig(out, dpi=120)
    return out


def per_thickness(directory, measured, column, ylabel, title, out):
    """series_table.csv's `column` ± its sd per thickness beside the measured table's (Table I);
    None where the series has no such column."""
    table = os.path.join(directory, "series_table.csv")
    if not os.path.exists(table):
        return None
    sim = np.atleast_1d(np.genfromtxt(table, delimiter=",", names=True))
    sd = column.replace("_kN", "_sd_kN").replace("_N", "_sd_N")
    if column not in sim.dtype.names:
        return None
    fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
    if measured:
        meas = np.atleast_1d(np.genfromtxt(measured, delimiter=",", names=True))
        if column in meas.dtype.names:
            ax.errorbar(meas["thickness_mm"], meas[column], yerr=meas[sd], fmt="s", capsize=3,
                        label="measured (Table I)")
    ax.errorbar(sim["thickness_mm"], sim[column], yerr=sim[sd], fmt="o", capsize=3,
                label="simulated (mean ± sd)")
    ax.set_xlabel("minimum punch separation [mm]")
    ax.set_ylabel(ylabel)
    ax.invert_xaxis()
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.savefig(out, dpi=120)
    return out


def sim_vs_measured(directory, measured, out):
    return per_thickness(directory, measured, "max_force_kN",
                         "max upper punch force [kN, press-equivalent when simulated]",
                         "Simulated and measured force at equal punch position (cf. Fig. 7)", out)


def press_curve(runs, curve, out):
    press = np.genfromtxt(curve, delimiter=",", names=True)
    # (force_kN, or upper_force_kN as `tabletsim calibrate --curve` reads it)
    force = "upper_force_kN" if "upper_force_kN" in press.dtype.names else "force_kN"
    for column in ("punch_position_mm", force):
        if column not in press.dtype.names:
            sys.exit("plots.py: %s needs columns punch_position_mm and upper_force_kN (or "
                     "force_kN) (found %s)" % (curve, ", ".join(press.dtype.names)))
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    ax.plot(press["punch_position_mm"], press[force], "k-", lw=2, label="press")
    for label, rows in runs:
        ax.plot(1e3 * rows["upper_punch_z"], rows["upper_force_press"], lw=1, label=label)
    ax.set_xlabel("upper punch position above the lower punch [mm]")
    ax.set_ylabel("upper punch force [kN; simulated: press-equivalent]")
    ax.invert_xaxis()
    ax.legend(fontsize=6)
    fig.savefig(out, dpi=120)
    return out


def breaking_test(directory, out):
    path = os.path.join(directory, "breaking.csv")
    if not os.path.exists(path):
        return None
    rows = np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True))
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    for angle in np.unique(rows["orientation_deg"]):
        r = rows[rows["orientation_deg"] == angle]
        k = int(np.argmax(r["platen_force_press_N"]))
        line, = ax.plot(1e3 * r["platen_travel"], r["platen_force_press_N"], lw=1,
                        label="%g°" % angle)
        ax.plot(1e3 * r["platen_travel"][k], r["platen_force_press_N"][k], "o",
                color=line.get_color())
    ax.set_xlabel("upper platen travel [mm]")
    ax.set_ylabel("platen force [N, press-equivalent]")
    ax.legend(title="orientation (○ breaking force)", fontsize=8)
    ax.set_title("Diametral test: force against travel")
    fig.savefig(out, dpi=120)
    return out


def breaking_vs_thickness(directory, measured, out):
    return per_thickness(directory, measured, "breaking_force_N",
                         "breaking force [N, press-equivalent when simulated]",
                         "Breaking force against thickness (sd over packings and orientations)",
                         out)


def punch_pressure(directory, out):
    """The punch faces at max compression (punch_pressure/*.vti, docs/outputs.md)."""
    events_path = os.path.join(directory, "events.json")
    if not os.path.exists(events_path) or not os.path.exists(
            os.path.join(directory, "punch_pressure.pvd")):
        return None
    import json
    events = {e["event"]: e for e in json.load(open(events_path))["events"]}
    if "max_compression" not in events:
        return None
    path = os.path.join(directory, "punch_pressure",
                        "punch_pressure_%06d.vti" % events["max_compression"]["frame"])
    if not os.path.exists(path):
        return None
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    fd = image.GetFieldData()
    name = fd.GetAbstractArray("RunName").GetValue(0)
    scale = fd.GetArray("ForceScale").GetValue(0)
    inner = 1e3 * vtk_to_numpy(fd.GetArray("ring_inner_radius"))
    outer = 1e3 * vtk_to_numpy(fd.GetArray("ring_outer_radius"))
    radius = outer[-1]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.4), constrained_layout=True)
    for punch, colour in (("upper_punch", "C0"), ("lower_punch", "C1")):
        rings = vtk_to_numpy(fd.GetArray(punch + "_ring_pressure"))
        force = fd.GetArray(punch + "_force").GetValue(0) / scale  # N at the press
        mean = force / (np.pi * (1e-3 * radius) ** 2) * 1e-6
        label = punch.replace("_", " ")
        left.stairs(rings, np.append(inner, outer[-1]), color=colour, lw=1.5,
                    label="%s (%.3g kN)" % (label, 1e-3 * force))
        left.axhline(mean, color=colour, ls="--", lw=0.8)
    left.set_xlabel("distance from the axis r [mm]")
    left.set_ylabel("mean pressure over the ring [MPa, press-equivalent]")
    left.set_xlim(0, radius)
    left.legend(title="dashed: force / die area", fontsize=8)
    left.set_title("Ring averages")
    nx, ny, _ = image.GetDimensions()
    pmap = vtk_to_numpy(image.GetPointData().GetArray("upper_punch_pressure")).reshape(ny, nx)
    shown = right.imshow(pmap, origin="lower", extent=(-radius, radius, -radius, radius),
                         cmap="magma", interpolation="nearest")
    right.add_patch(plt.Circle((0, 0), radius, fill=False, color="0.5", lw=0.8))
    right.set_xlabel("x [mm]")
    right.set_ylabel("y [mm]")
    right.set_title("Upper punch face: contact patches")
    fig.colorbar(shown, ax=right, label="pressure [MPa, press-equivalent]")
    fig.suptitle("%s: punch pressure at max compression (t = %.3f s)"
                 % (name, events["max_compression"]["time"]))
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("directory")
    p.add_argument("out_dir")
    p.add_argument("--measured", help="CSV shaped like Table I (thickness_mm, max_force_kN, ...)")
    p.add_argument("--press-curve", help="CSV with punch_position_mm, upper_force_kN (or force_kN)")
    a = p.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)
    runs = tablets(a.directory)
    written = [force_vs_position(runs, os.path.join(a.out_dir, "force_vs_position.png")),
               bonds_vs_force(runs, os.path.join(a.out_dir, "bonds_vs_force.png"))]
    if a.measured:
        written.append(sim_vs_measured(a.directory, a.measured,
                                       os.path.join(a.out_dir, "sim_vs_measured.png")))
    if a.press_curve:
        written.append(press_curve(runs, a.press_curve, os.path.join(a.out_dir, "press_curve.png")))
    written.append(breaking_test(a.directory, os.path.join(a.out_dir, "breaking_test.png")))
    written.append(breaking_vs_thickness(a.directory, a.measured,
                                         os.path.join(a.out_dir, "breaking_vs_thickness.png")))
    written.append(punch_pressure(a.directory, os.path.join(a.out_dir, "punch_pressure.png")))
    for w in written:
        if w:
            print(w)


if __name__ == "__main__":
    main()
