#!/usr/bin/python3
"""rh_map.py — the (r, h) bond-strength map of a run as a figure like the paper's Fig. 9.

    /usr/bin/python3 viz/rh_map.py RUN_DIR OUT.png [--event max_compression]

Reads the run's fields/rh_map_NNNNNN.csv nearest the event (events.json, rh_maps.pvd) and draws,
mirrored about the axis: the azimuthal average of the coarse-grained mean bond strength, the
paper's nearest-bonds average of F_BMax, and the bond-strength density.
"""
import argparse
import json
import os
import sys
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def map_file(run_dir, event):
    pvd = os.path.join(run_dir, "rh_maps.pvd")
    if not os.path.exists(pvd):
        sys.exit("rh_map.py: %s has no rh_maps.pvd; was it written with output.fields = true?"
                 % run_dir)
    entries = [(float(d.get("timestep")), d.get("file"))
               for d in ET.parse(pvd).getroot().iter("DataSet")]
    target = entries[-1][0]
    events = os.path.join(run_dir, "events.json")
    if os.path.exists(events):
        for e in json.load(open(events))["events"]:
            if e["event"] == event:
                target = float(e["time"])
    t, vti = min(entries, key=lambda e: abs(e[0] - target))
    return t, os.path.join(run_dir, os.path.splitext(vti)[0] + ".csv")


def load_map(csv):
    data = np.genfromtxt(csv, delimiter=",", names=True)
    r, h = np.unique(data["r_m"]), np.unique(data["h_m"])
    grid = {n: data[n].reshape(len(h), len(r)) for n in data.dtype.names[2:]}
    return r, h, grid


def run_name_and_radius(run_dir):
    """The run's name (not its directory's) and die radius [m], from config.resolved.toml."""
    import tomllib
    path = os.path.join(run_dir, "config.resolved.toml")
    if not os.path.exists(path):
        return os.path.basename(os.path.abspath(run_dir)), None
    with open(path, "rb") as f:
        config = tomllib.load(f)
    diameter = config.get("die", {}).get("diameter")
    return config.get("name", os.path.basename(os.path.abspath(run_dir))), \
        0.5 * diameter if diameter else None


def mirrored(values):
    return np.concatenate([values[:, ::-1], values], axis=1)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("out")
    p.add_argument("--event", default="max_compression")
    a = p.parse_args()
    t, csv = map_file(a.run_dir, a.event)
    r, h, grid = load_map(csv)
    dr = r[1] - r[0] if len(r) > 1 else 1e-4
    extent = [-1e3 * (r[-1] + 0.5 * dr), 1e3 * (r[-1] + 0.5 * dr), 1e3 * (h[0] - 0.5 * dr),
              1e3 * (h[-1] + 0.5 * dr)]
    panels = [("mean_bond_strength", 1e3, "mean bond strength (3-D field) [mN]"),
              ("nearest_bonds_strength", 1e3, "nearest-bonds average F_BMax (paper) [mN]"),
              ("bond_strength_density", 1e-9, "bond strength density [N/mm³]")]
    run_name, radius = run_name_and_radius(a.run_dir)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
    for ax, (name, scale, title) in zip(axes, panels):
        im = ax.imshow(scale * mirrored(grid[name]), origin="lower", extent=extent,
                       cmap="inferno", aspect="equal", interpolation="bilinear")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("r [mm] (mirrored about the axis)")
        ax.set_ylabel("h above the lower punch [mm]")
        if radius:  # (the map's outer cells reach past the die wall; the die ends at R)
            ax.set_xlim(-1e3 * radius, 1e3 * radius)
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle("%s — %s, t = %.1f ms" % (run_name, a.event.replace("_", " "), 1e3 * t))
    fig.savefig(a.out, dpi=120)
    print(a.out)


if __name__ == "__main__":
    main()
