"""test_plugin.py — the ParaView OpenVDB plugin reads a run's fields (run under pvpython).

    pvpython tests/viz/test_plugin.py RUN_DIR

Checks, against the run's own records: one time step per field file (fields.vdbseries), the five
grids as point arrays, the voxel size of the files, the last frame's simulated time, and the
conservation integrals — bond_strength_density integrates to Σ F_BMax = S_t · N (Eq. 6) and
bond_density to the bond count, each to 1e-4 (float32 voxels); at max compression solid_fraction
over the die's volume between the punches gives summary.json's relative density within 0.5 % (the
sampled union of the spheres against the lens-corrected sum), lies within [0, 1], and nothing is
outside the tablet: every grid is 0 where tablet_mask is, and the image spans the pressed tablet
alone (its height within a voxel of h_min).
"""
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
from paraview.simple import LoadPlugin, servermanager  # noqa: E402
from vtkmodules.util import numpy_support  # noqa: E402

run = sys.argv[1]
LoadPlugin(os.path.join(HERE, "..", "..", "viz", "plugins", "tabletsim_vdb_reader.py"),
           remote=False, ns=globals())
series = json.load(open(os.path.join(run, "fields.vdbseries")))["files"]
summary = json.load(open(os.path.join(run, "summary.json")))
failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what)
    if not condition:
        failures.append(what)


reader = TabletsimVDBReader(FileName=os.path.join(run, "fields.vdbseries"))  # noqa: F821
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
check(len(times) == len(series), "%d time steps for %d files" % (len(times), len(series)))
check(all(abs(t - e["time"]) <= 1e-12 * max(1.0, e["time"]) for t, e in zip(times, series)),
      "time steps are the files' times")
reader.UpdatePipeline(times[-1])
image = servermanager.Fetch(reader)
names = sorted(image.GetPointData().GetArrayName(i)
               for i in range(image.GetPointData().GetNumberOfArrays()))
check(names == ["bond_density", "bond_strength_density", "mean_bond_strength", "solid_fraction",
               "tablet_mask"], "arrays %s" % names)
import pyopenvdb  # noqa: E402
voxel = pyopenvdb.readMetadata(os.path.join(run, series[-1]["name"]))["voxel_size_m"]
check(abs(image.GetSpacing()[0] - voxel) <= 1e-12 * voxel, "spacing %.6g m = voxel size" % voxel)
t = image.GetFieldData().GetArray("TimeValue").GetValue(0)
check(abs(t - summary["simulated_time_s"]) <= 1e-9, "last frame at t = %.6f s" % t)
volume = voxel ** 3


def values(data, name):
    return numpy_support.vtk_to_numpy(data.GetPointData().GetArray(name)).astype(float)


def integral(name):
    return values(image, name).sum() * volume


strength_sum = summary["S_t"] * summary["n_particles"]
bonds = integral("bond_strength_density")
check(abs(bonds / strength_sum - 1) < 1e-4,
      "∫ bond_strength_density = %.7g N, Σ F_BMax = %.7g N" % (bonds, strength_sum))
count = integral("bond_density")
check(abs(count / summary["bonds_final"] - 1) < 1e-4,
      "∫ bond_density = %.4f, bonds %d" % (count, summary["bonds_final"]))

# At max compression: the solid fraction against the relative density, nothing outside the tablet.
events = {e["event"]: e for e in json.load(open(os.path.join(run, "events.json")))["events"]}
reader.UpdatePipeline(events["max_compression"]["time"])
pressed = servermanager.Fetch(reader)
die_diameter = float([line.split("=")[1] for line in open(os.path.join(run, "config.resolved.toml"))
                      if line.startswith("diameter =")][-1])
die_volume = np.pi * die_diameter ** 2 / 4 * summary["h_min_m"]
solid = values(pressed, "solid_fraction")
density = solid.sum() * volume / die_volume
check(abs(density / summary["relative_density_max"] - 1) < 0.005,
      "∫ solid_fraction / die volume = %.5f, relative_density_max %.5f"
      % (density, summary["relative_density_max"]))
check(solid.min() >= 0 and solid.max() <= 1, "solid_fraction within [0, 1] (max %.4f)" % solid.max())
outside = values(pressed, "tablet_mask") == 0
worst = max(abs(values(pressed, n)[outside]).max(initial=0.0) for n in names if n != "tablet_mask")
check(worst == 0, "every grid 0 outside the tablet (%d voxels outside; largest value there %g)"
      % (outside.sum(), worst))
z0, z1 = pressed.GetBounds()[4:6]
check(z1 - z0 <= summary["h_min_m"] + voxel * 1.0001,
      "image height %.4g mm for h_min %.4g mm" % (1e3 * (z1 - z0), 1e3 * summary["h_min_m"]))
sys.exit(1 if failures else 0)
