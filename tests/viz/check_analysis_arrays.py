"""The analysis arrays of a whole-cycle run at max compression, read back as a user reads them.

Checks, with the frame files of the max_compression event:
  - the Love–Weber stresses: the volume average of σ_zz over the tablet (Σ v_i σ_i / (π R² h))
    against the punches' mean force over the die's area, within 3 % (with die-wall friction the
    axial force falls from the upper punch to the lower one, and the volume average sits near
    their mean; the upper punch alone is printed for reference);
  - the punch pressure: each punch's map integrates, and its rings sum, to that punch's force
    (press-equivalent) to 1e-9;
  - the contact network: its particle pairs are the particles' coordination / 2, its
    wall contacts' normal forces sum to the walls' normal forces;
  - the bonds: load_ratio = −force / F_BMax and overlap from the particles' centres;
  - every file's Units field names each of its arrays, and the walls carry their names.
Usage: python3 check_analysis_arrays.py RUN_DIRECTORY
"""
import json
import math
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLPolyDataReader

run = sys.argv[1]
events = {e["event"]: e for e in json.load(open(f"{run}/events.json"))["events"]}
frame = events["max_compression"]["frame"]
failures = []


def check(ok, message):
    print(("ok   " if ok else "FAIL ") + message)
    if not ok:
        failures.append(message)


def read(kind, ext="vtp"):
    reader = vtkXMLPolyDataReader() if ext == "vtp" else vtkXMLImageDataReader()
    reader.SetFileName(f"{run}/{kind}/{kind}_{frame:06d}.{ext}")
    reader.Update()
    return reader.GetOutput()


def strings(data, name):
    a = data.GetFieldData().GetAbstractArray(name)
    return [a.GetValue(i) for i in range(a.GetNumberOfValues())]


def arrays(attributes):
    return {attributes.GetArrayName(i): vtk_to_numpy(attributes.GetArray(i))
            for i in range(attributes.GetNumberOfArrays()) if attributes.GetArray(i) is not None}


particles, walls, contacts, bonds = read("particles"), read("walls"), read("contacts"), read("bonds")
pressure = read("punch_pressure", "vti")
p = arrays(particles.GetPointData())
scale = particles.GetFieldData().GetArray("ForceScale").GetValue(0)

# Walls: names, forces and the punches' heights.
names = strings(walls, "WallNames")
check(names == ["die", "lower_punch", "upper_punch"], f"WallNames {names}")
w = arrays(walls.GetCellData())
cell_names = walls.GetCellData().GetAbstractArray("wall_name")
check(all(cell_names.GetValue(c) == names[w["wall"][c]] for c in range(walls.GetNumberOfCells())),
      "every wall cell's wall_name is its wall's")
force = {names[w["wall"][c]]: w["normal_force"][c] for c in range(walls.GetNumberOfCells())}
points = vtk_to_numpy(walls.GetPoints().GetData())
height = {}
for c in range(walls.GetNumberOfCells()):
    ids = walls.GetCell(c).GetPointIds()
    height[names[w["wall"][c]]] = points[ids.GetId(0)][2]
h = height["upper_punch"] - height["lower_punch"]
die_cells = [k for k in range(walls.GetNumberOfCells()) if names[w["wall"][k]] == "die"]
die_radius = max(np.hypot(*points[walls.GetCell(k).GetPointIds().GetId(0)][:2]) for k in die_cells)
area = math.pi * die_radius ** 2

# Stress against the punches.
v = 4.0 / 3.0 * math.pi * p["radius"] ** 3
mean_zz = (v * p["stress"][:, 8]).sum() / (area * h)
mean_punch = 0.5 * (force["upper_punch"] + force["lower_punch"])
ratio = -mean_zz * area / mean_punch
print(f"     volume-averaged sigma_zz {mean_zz:.6g} Pa; punches' mean force / area "
      f"{-mean_punch / area:.6g} Pa; upper punch alone {-force['upper_punch'] / area:.6g} Pa "
      f"(ratio {-mean_zz * area / force['upper_punch']:.4f}); lower/upper "
      f"{force['lower_punch'] / force['upper_punch']:.4f}")
check(abs(ratio - 1) < 0.03, f"mean axial stress / punches' mean pressure = {ratio:.4f} (within 3 %)")
trace = p["stress"][:, 0] + p["stress"][:, 4] + p["stress"][:, 8]
check(np.allclose(p["pressure"], -trace / 3, rtol=1e-12, atol=1e-9 * abs(trace).max()),
      "pressure = -tr(sigma)/3")
check((p["von_mises"] >= 0).all() and (p["contact_force_sum"] > 0).sum() > 0.9 * len(v),
      "von Mises >= 0, 90 % of the pellets carry contact force")

# Punch pressure: maps and rings against the punches' forces (MPa at the press).
fd = pressure.GetFieldData()
spacing = pressure.GetSpacing()
inner = vtk_to_numpy(fd.GetArray("ring_inner_radius"))
outer = vtk_to_numpy(fd.GetArray("ring_outer_radius"))
for punch in ("upper_punch", "lower_punch"):
    expected = force[punch] / scale  # N at the press
    pmap = vtk_to_numpy(pressure.GetPointData().GetArray(f"{punch}_pressure"))
    integral = pmap.sum() * 1e6 * spacing[0] * spacing[1]
    rings = vtk_to_numpy(fd.GetArray(f"{punch}_ring_pressure"))
    ring_sum = (rings * 1e6 * math.pi * (outer ** 2 - inner ** 2)).sum()
    check(abs(integral / expected - 1) < 1e-9 and abs(ring_sum / expected - 1) < 1e-9,
          f"{punch}: map integral {integral:.6g} N, rings {ring_sum:.6g} N, force {expected:.6g} N "
          f"(press-equivalent); peak {pmap.max():.4g} MPa, mean {expected / area * 1e-6:.4g} MPa")

# Contact network.
c = arrays(contacts.GetCellData())
pairs = c["id_b"] >= 0
# (coordination counts the touching pairs and every bonded pair, whose bond acts apart too)
check(2 * pairs.sum() == p["coordination"].sum(),
      f"particle pairs {pairs.sum()} = coordination sum / 2 ({p['coordination'].sum()} / 2)")
for wall, name in enumerate(names):
    total = c["normal_force"][c["wall"] == wall].sum()
    check(abs(total - force[name]) <= 1e-9 * max(1.0, abs(force[name])),
          f"{name}: contacts' normal forces {total:.9g} N = the wall's {force[name]:.9g} N")
check(c["bonded"][pairs].sum() == bonds.GetNumberOfCells() - arrays(bonds.GetCellData())["broken"].sum(),
      "bonded contacts = live bonds")

# Bonds.
b = arrays(bonds.GetCellData())
live = b["broken"] == 0
check(np.allclose(b["load_ratio"][live], -b["force"][live] / b["F_BMax"][live], rtol=1e-12),
      "load_ratio = -force / F_BMax")
index = {int(i): k for k, i in enumerate(p["id"])}
xyz = vtk_to_numpy(particles.GetPoints().GetData())
ia = np.array([index[int(i)] for i in b["id_a"][live]])
ib = np.array([index[int(i)] for i in b["id_b"][live]])
geometric = p["radius"][ia] + p["radius"][ib] - np.linalg.norm(xyz[ib] - xyz[ia], axis=1)
check(np.allclose(b["overlap"][live], geometric, rtol=1e-9, atol=1e-15), "bond overlap from the centres")

# Units.
for label, data, attributes in (("particles", particles, particles.GetPointData()),
                                ("bonds", bonds, bonds.GetCellData()),
                                ("walls", walls, walls.GetCellData()),
                                ("contacts", contacts, contacts.GetCellData()),
                                ("punch_pressure", pressure, pressure.GetPointData())):
    listed = {u.split(": ")[0] for u in strings(data, "Units")}
    names_here = {attributes.GetArrayName(i) for i in range(attributes.GetNumberOfArrays())}
    check(names_here <= listed, f"{label}: Units names every array ({sorted(names_here - listed)} missing)")

sys.exit(1 if failures else 0)
