"""test_plugin.py — the ParaView OpenVDB plugin reads a run's fields (run under pvpython).

    pvpython tests/viz/test_plugin.py RUN_DIR

Checks, against the run's own records: one time step per field file (fields.vdbseries), the four
grids as point arrays, the voxel size of the files, the last frame's simulated time, and the
conservation integrals — solid_fraction integrates to the total sphere volume and
bond_strength_density to Σ F_BMax = S_t · N (Eq. 6), each within 1 %.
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
check(names == ["bond_density", "bond_strength_density", "mean_bond_strength", "solid_fraction"],
      "arrays %s" % names)
import pyopenvdb  # noqa: E402
voxel = pyopenvdb.readMetadata(os.path.join(run, series[-1]["name"]))["voxel_size_m"]
check(abs(image.GetSpacing()[0] - voxel) <= 1e-12 * voxel, "spacing %.6g m = voxel size" % voxel)
t = image.GetFieldData().GetArray("TimeValue").GetValue(0)
check(abs(t - summary["simulated_time_s"]) <= 1e-9, "last frame at t = %.6f s" % t)
volume = voxel ** 3


def integral(name):
    return numpy_support.vtk_to_numpy(image.GetPointData().GetArray(name)).astype(float).sum() * volume


solid = integral("solid_fraction")
check(abs(solid / summary["sphere_volume_m3"] - 1) < 0.01,
      "∫ solid_fraction = %.5g m³, sphere volume %.5g" % (solid, summary["sphere_volume_m3"]))
strength_sum = summary["S_t"] * summary["n_particles"]
bonds = integral("bond_strength_density")
check(abs(bonds / strength_sum - 1) < 0.01,
      "∫ bond_strength_density = %.5g N, Σ F_BMax = %.5g N" % (bonds, strength_sum))
count = integral("bond_density")
check(abs(count / summary["bonds_final"] - 1) < 0.01,
      "∫ bond_density = %.2f, bonds %d" % (count, summary["bonds_final"]))
sys.exit(1 if failures else 0)
