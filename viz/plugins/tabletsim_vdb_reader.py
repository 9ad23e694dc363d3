"""tabletsim_vdb_reader.py — a ParaView reader plugin for tabletsim's OpenVDB field files.

ParaView 5.11 cannot open .vdb files. This plugin reads them with pyopenvdb (Debian's
python3-openvdb) and hands ParaView image data: one point array per grid (bond_strength_density,
bond_density, mean_bond_strength, solid_fraction, tablet_mask), points at the voxel centres in
metres. Each time step's image spans that frame's tablet alone (its grids' voxels), so the pressed
tablet is not a thin band in the box of the whole fill.

Open either one field file (fields/bond_strength_NNNNNN.vdb) or the run's time series index
`fields.vdbseries` (ParaView's JSON file-series layout: every file with its simulated time).

Load it once per session (Tools > Manage Plugins > Load New) or for every session with
    export PV_PLUGIN_PATH=/path/to/tabletsim/viz/plugins
"""
import inspect
import json
import os

import numpy as np

# Debian's ParaView 5.11 imports inspect.getargspec, which Python 3.11 removed; the decorators only
# read `.args`, which getfullargspec provides too.
if not hasattr(inspect, "getargspec"):
    inspect.getargspec = inspect.getfullargspec

from paraview.util.vtkAlgorithm import (VTKPythonAlgorithmBase, smdomain, smhint, smproperty,
                                        smproxy)


def read_series(path):
    """(file paths, times) of a .vdbseries index or a single .vdb file."""
    if path.endswith(".vdbseries"):
        with open(path) as f:
            entries = json.load(f)["files"]
        base = os.path.dirname(os.path.abspath(path))
        return [os.path.join(base, e["name"]) for e in entries], [float(e["time"]) for e in entries]
    import pyopenvdb
    meta = pyopenvdb.readMetadata(path)
    return [path], [float(meta.get("time_s", 0.0))]


def index_box(path):
    """Grid names, voxel size and the union of the active index boxes of one file's grids."""
    import pyopenvdb
    names, voxel, lo, hi = [], None, None, None
    for g in pyopenvdb.readAllGridMetadata(path):
        names.append(g.name)
        voxel = g.transform.voxelSize()[0]
        if int(g.metadata.get("file_voxel_count", 0)) == 0:
            continue
        b0, b1 = np.array(g.metadata["file_bbox_min"]), np.array(g.metadata["file_bbox_max"])
        lo = b0 if lo is None else np.minimum(lo, b0)
        hi = b1 if hi is None else np.maximum(hi, b1)
    if lo is None:
        lo = hi = np.zeros(3, dtype=int)
    return names, voxel, lo.astype(int), hi.astype(int)


def file_layout(paths):
    """Grid names (over all files), voxel size, the union of the files' index boxes, and each
    file's own box."""
    names, voxel, lo, hi, boxes = [], None, None, None, []
    for p in paths:
        file_names, voxel, b0, b1 = index_box(p)
        names += [n for n in file_names if n not in names]
        boxes.append((b0, b1))
        lo = b0 if lo is None else np.minimum(lo, b0)
        hi = b1 if hi is None else np.maximum(hi, b1)
    if lo is None:
        lo = hi = np.zeros(3, dtype=int)
    return names, voxel, lo, hi, boxes


def fill_image(image, path, names, voxel, lo, hi):
    """Copies every grid of one file into image (extent lo..hi in index space)."""
    import pyopenvdb
    from vtkmodules.util import numpy_support
    grids, meta = pyopenvdb.readAll(path)
    image.SetExtent(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
    image.SetSpacing(voxel, voxel, voxel)
    image.SetOrigin(0.0, 0.0, 0.0)  # index (0,0,0) sits at the world origin (io/vdb_file.cpp)
    shape = tuple(int(x) for x in (hi - lo + 1))
    by_name = {g.name: g for g in grids}
    for name in names:
        values = np.zeros(shape, dtype=np.float32)
        if name in by_name:
            by_name[name].copyToArray(values, ijk=tuple(int(x) for x in lo))
        array = numpy_support.numpy_to_vtk(values.ravel(order="F"), deep=1)
        array.SetName(name)
        image.GetPointData().AddArray(array)
    if "mean_bond_strength" in names:
        image.GetPointData().SetActiveScalars("mean_bond_strength")
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkStringArray
    t = vtkDoubleArray()
    t.SetName("TimeValue")
    t.InsertNextValue(float(meta.get("time_s", 0.0)))
    image.GetFieldData().AddArray(t)
    for key in ("run_name", "event", "phase"):
        s = vtkStringArray()
        s.SetName(key)
        s.InsertNextValue(str(meta.get(key, "")))
        image.GetFieldData().AddArray(s)


@smproxy.reader(name="TabletsimVdbReader", label="Tabletsim VDB Reader",
                extensions="vdb vdbseries", file_description="tabletsim OpenVDB fields")
class TabletsimVdbReader(VTKPythonAlgorithmBase):
    """Reads tabletsim field files (.vdb) or their time series (.vdbseries) as image data."""

    def __init__(self):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1,
                                        outputType="vtkImageData")
        self._filename = None
        self._files, self._times = [], []
        self._layout = None

    @smproperty.stringvector(name="FileName")
    @smdomain.filelist()
    @smhint.filechooser(extensions="vdb vdbseries", file_description="tabletsim OpenVDB fields")
    def SetFileName(self, name):
        if name != self._filename:
            self._filename = name
            self._layout = None
            self.Modified()

    @smproperty.doublevector(name="TimestepValues", information_only="1",
                             si_class="vtkSITimeStepsProperty")
    def GetTimestepValues(self):
        self._load_layout()
        return self._times if len(self._times) > 1 else None

    def _load_layout(self):
        if self._layout is None and self._filename:
            self._files, self._times = read_series(self._filename)
            self._layout = file_layout(self._files)

    def RequestInformation(self, request, inInfoVec, outInfoVec):
        from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
        self._load_layout()
        info = outInfoVec.GetInformationObject(0)
        info.Remove(sddp.TIME_STEPS())
        info.Remove(sddp.TIME_RANGE())
        if self._layout is None:
            return 1
        names, voxel, lo, hi, _ = self._layout
        info.Set(sddp.WHOLE_EXTENT(), int(lo[0]), int(hi[0]), int(lo[1]), int(hi[1]),
                 int(lo[2]), int(hi[2]))
        for t in self._times:
            info.Append(sddp.TIME_STEPS(), t)
        if self._times:
            info.Append(sddp.TIME_RANGE(), self._times[0])
            info.Append(sddp.TIME_RANGE(), self._times[-1])
        return 1

    def RequestData(self, request, inInfoVec, outInfoVec):
        from vtkmodules.vtkCommonDataModel import vtkImageData
        from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
        self._load_layout()
        info = outInfoVec.GetInformationObject(0)
        k = 0
        if info.Has(sddp.UPDATE_TIME_STEP()) and self._times:
            t = info.Get(sddp.UPDATE_TIME_STEP())
            # The last frame at or before the requested time.
            k = max([i for i, ti in enumerate(self._times) if ti <= t * (1 + 1e-12)] or [0])
        names, voxel, _, _, boxes = self._layout
        lo, hi = boxes[k]  # this frame's tablet, inside the union the pipeline was told of
        fill_image(vtkImageData.GetData(outInfoVec), self._files[k], names, voxel, lo, hi)
        return 1
