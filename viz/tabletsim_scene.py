"""tabletsim_scene.py — the ParaView scene of a run directory, shared by stills, movie and states.

Run under pvbatch (offscreen, Xvfb). Builds: particles as sphere glyphs sized by radius in a
cut-away die (the half nearer the camera removed), bonds as tubes coloured by F_BMax, the die
surface (translucent) and the punches (solid discs), and optionally a slice of the OpenVDB
bond-strength field through the axis. The stills and the movie look at the cut from slightly
above and to the side (oblique_camera), so the cut face and the punch faces read as surfaces.
"""
import json
import os

import numpy as np
from paraview.simple import (Clip, ColorBy, ExtractSurface, GetActiveViewOrCreate,
                             GetColorTransferFunction, GetScalarBar, Glyph, LoadPalette, LoadPlugin, PVDReader,
                             Show, Slice, Text, Threshold, Tube)

VIZ_DIR = os.path.dirname(os.path.abspath(__file__))
PLUGIN = os.path.join(VIZ_DIR, "plugins", "tabletsim_vdb_reader.py")


def read_json(path):
    with open(path) as f:
        return json.load(f)


def event_time(run_dir, name, default=None):
    """Simulated time of an event (events.json), e.g. 'max_compression'; default if absent."""
    path = os.path.join(run_dir, "events.json")
    if os.path.exists(path):
        for e in read_json(path)["events"]:
            if e["event"] == name:
                return float(e["time"])
    return default


INTEGER_ARRAYS = ("bonds", "coordination", "id", "phase", "fragment")  # counts and labels
# Colour-bar titles with units; forces and stresses in the frames are simulated (×1/ForceScale at
# the press).
PARTICLE_TITLES = {"bonds": "bonds per particle", "coordination": "contacts per particle",
                   "fragment": "fragment", "contact_force_sum": "contact force sum [N, simulated]",
                   "pressure": "pressure [Pa, simulated]", "von_mises": "von Mises stress [Pa, "
                   "simulated]", "speed": "speed [m/s]", "height": "height [mm]"}
TEST_EVENTS = ("test_start", "peak_force", "broken", "test_end")  # a breaking test's events


def integer_labels(bar):
    """A colour bar of counts: whole-number labels, ends included."""
    bar.AutomaticLabelFormat = 0
    bar.LabelFormat = "%.0f"
    bar.RangeLabelFormat = "%.0f"


def run_name(run_dir):
    """The run's name (summary.json, else config.resolved.toml, else the directory's)."""
    path = os.path.join(run_dir, "summary.json")
    if os.path.exists(path):
        name = read_json(path).get("name")
        if name:
            return name
    return os.path.basename(os.path.abspath(run_dir))


def event_names(run_dir):
    """The names of the events events.json records, each once, in the order they first occur
    (each breaking test records its own test_start, peak_force, …)."""
    path = os.path.join(run_dir, "events.json")
    if not os.path.exists(path):
        return []
    return list(dict.fromkeys(e["event"] for e in read_json(path)["events"]))


def frame_times(pvd):
    """Times listed in a .pvd collection."""
    import xml.etree.ElementTree as ET
    return [float(d.get("timestep")) for d in ET.parse(pvd).getroot().iter("DataSet")]


class PressCurve:
    """series.csv of a run: upper punch force (press kN), punch position and bonds against time."""

    def __init__(self, run_dir):
        path = os.path.join(run_dir, "series.csv")
        self.ok = os.path.exists(path)
        if self.ok:
            data = np.genfromtxt(path, delimiter=",", names=True)
            self.t = np.atleast_1d(data["t"])
            self.force = np.atleast_1d(data["upper_force_press"])
            self.z = np.atleast_1d(data["upper_punch_z"])
            self.bonds = np.atleast_1d(data["bonds"])

    def label(self, t):
        if not self.ok or t < self.t[0]:
            return "t = %7.2f ms   filling the die" % (1e3 * t)
        f = np.interp(t, self.t, self.force)
        z = np.interp(t, self.t, self.z)
        n = np.interp(t, self.t, self.bonds)
        return ("t = %7.2f ms   punch at %.2f mm   upper punch force %6.2f kN (press-equivalent)"
                "   bonds %4d"
                % (1e3 * t, 1e3 * z, f, int(round(n))))


def setup_view(width, height):
    from paraview.simple import _DisableFirstRenderCameraReset
    _DisableFirstRenderCameraReset()
    LoadPalette("WhiteBackground")
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [width, height]
    view.OrientationAxesVisibility = 0
    return view


def cut_away(source, whole_cells=True, depth=0.0):
    """Keeps the half y ≥ depth (the far half for a camera on −y): whole cells (particles, bonds),
    or cut along the plane (the walls' surfaces, so a punch is a half disc)."""
    clip = Clip(Input=source)
    clip.ClipType = "Plane"
    clip.ClipType.Origin = [0.0, depth, 0.0]
    clip.ClipType.Normal = [0.0, 1.0, 0.0]
    clip.Invert = 0
    clip.Crinkleclip = 1 if whole_cells else 0
    return clip


def bond_tubes(bonds, broken, radius):
    """Tubes of the cut-away half's live bonds, or of those broken since the frame before."""
    chosen = Threshold(Input=bonds)
    chosen.Scalars = ["CELLS", "broken"]
    chosen.LowerThreshold, chosen.UpperThreshold = (0.5, 1.0) if broken else (0.0, 0.5)
    tubes = Tube(Input=ExtractSurface(Input=cut_away(chosen)))
    tubes.Radius = radius
    tubes.NumberofSides = 8
    return tubes


def build_scene(run_dir, view, color_particles_by="bonds", bonds_range=None, show_field=False,
                field_view=None, show_broken=False, slab=True):
    """Sets up every source and representation; returns a dict of the pipeline objects. The field
    slice goes into field_view when given (with the die walls), else into view."""
    scene = {}
    particles = PVDReader(FileName=os.path.join(run_dir, "particles.pvd"))
    scene["particles"] = particles
    # With `slab`, the spheres of a slab one diameter deep behind the cut are left out too, so
    # the bonds of that slab lie in front of the far spheres instead of inside them.
    particles.UpdatePipeline()
    r0, r1 = particles.GetPointDataInformation().GetArray("radius").GetRange()
    clipped = cut_away(particles, depth=r0 + r1 if slab else 0.0)
    glyphs = Glyph(Input=clipped, GlyphType="Sphere")
    glyphs.ScaleArray = ["POINTS", "radius"]
    glyphs.ScaleFactor = 2.0
    glyphs.OrientationArray = ["POINTS", "No orientation array"]
    glyphs.GlyphMode = "All Points"
    glyphs.GlyphType.ThetaResolution = 16
    glyphs.GlyphType.PhiResolution = 12
    scene["glyphs"] = glyphs
    # The spheres cut at the upper punch's face (set_punch_cut): a pellet overlapping the punch
    # is drawn flattened against it, as the overlap model has it, not poking through.
    below = Clip(Input=glyphs)
    below.ClipType = "Plane"
    below.ClipType.Origin = [0.0, 0.0, 1.0]
    below.ClipType.Normal = [0.0, 0.0, 1.0]
    below.Invert = 1
    below.Crinkleclip = 0
    scene["punch_cut"] = below
    gd = Show(below, view)
    ColorBy(gd, ("POINTS", color_particles_by))
    lut = GetColorTransferFunction(color_particles_by)
    lut.ApplyPreset("Viridis (matplotlib)", True)
    if color_particles_by == "bonds":
        lut.RescaleTransferFunction(0.0, 12.0)
    lut.AutomaticRescaleRangeMode = "Never"
    gd.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = PARTICLE_TITLES.get(color_particles_by, color_particles_by)
    bar.ComponentTitle = ""
    if color_particles_by in INTEGER_ARRAYS:
        integer_labels(bar)
    scene["particles_display"] = gd

    bonds_path = os.path.join(run_dir, "bonds.pvd")
    if os.path.exists(bonds_path):
        bonds = PVDReader(FileName=bonds_path)
        tubes = bond_tubes(bonds, broken=False, radius=0.05e-3)
        td = Show(tubes, view)
        ColorBy(td, ("CELLS", "F_BMax"))
        blut = GetColorTransferFunction("F_BMax")
        blut.ApplyPreset("Inferno (matplotlib)", True)
        if bonds_range:
            blut.RescaleTransferFunction(*bonds_range)
        blut.AutomaticRescaleRangeMode = "Never" if bonds_range else "Grow and update on 'Apply'"
        td.SetScalarBarVisibility(view, True)
        GetScalarBar(blut, view).Title = "bond strength F_BMax [N, simulated]"
        GetScalarBar(blut, view).ComponentTitle = ""
        GetScalarBar(blut, view).RangeLabelFormat = "%-#6.2g"
        scene["tubes_display"] = td
        GetScalarBar(blut, view).WindowLocation = "Upper Right Corner"
        scene["bonds"] = bonds
        scene["tubes"] = tubes
        if show_broken:  # the bonds broken since the frame before, in red
            cracks = bond_tubes(bonds, broken=True, radius=0.08e-3)
            cd = Show(cracks, view)
            cd.ColorArrayName = [None, ""]
            cd.DiffuseColor = [0.85, 0.1, 0.1]
            cd.AmbientColor = [0.85, 0.1, 0.1]
            scene["cracks"] = cracks

    walls = PVDReader(FileName=os.path.join(run_dir, "walls.pvd"))
    # The die's bore translucent, the punches and platens (planes) solid; runs written before the
    # walls carried `plane` have the die as wall 0 and planes after it.
    walls.UpdatePipeline()
    kind = "plane" if walls.GetCellDataInformation().GetArray("plane") else "wall"
    planes = (0.5, 1.5) if kind == "plane" else (0.5, 1e9)
    for name, (lo, hi), opacity, colour in (("die", (-0.5, 0.5), 0.18, [0.55, 0.6, 0.68]),
                                            ("punches", planes, 1.0, [0.62, 0.64, 0.68])):
        part = Threshold(Input=walls)
        part.Scalars = ["CELLS", kind]
        part.LowerThreshold, part.UpperThreshold = lo, hi
        wd = Show(cut_away(part, whole_cells=False), view)
        wd.ColorArrayName = [None, ""]
        wd.DiffuseColor = colour
        wd.AmbientColor = colour
        wd.Opacity = opacity
        scene[name + "_display"] = wd
    scene["walls"] = walls

    series = os.path.join(run_dir, "fields.vdbseries")
    if show_field and os.path.exists(series):
        LoadPlugin(PLUGIN, remote=False, ns=globals())
        field = globals()["TabletsimVDBReader"](FileName=series)
        plane = Slice(Input=field)
        plane.SliceType = "Plane"
        plane.SliceType.Origin = [0.0, 0.0, 0.0]
        plane.SliceType.Normal = [0.0, 1.0, 0.0]
        # Only the die's interior: the coarse-grained tails beyond the walls are left out.
        radius, height = die_size(run_dir)
        cut = Clip(Input=plane)
        cut.ClipType = "Box"
        cut.ClipType.Position = [-radius, -radius, 0.0]
        cut.ClipType.Length = [2 * radius, 2 * radius, height]
        cut.Invert = 1
        scene["field_clip"] = cut
        fview = field_view or view
        fd = Show(cut, fview)
        ColorBy(fd, ("POINTS", "bond_strength_density"))
        flut = GetColorTransferFunction("bond_strength_density")
        flut.ApplyPreset("Inferno (matplotlib)", True)
        fd.SetScalarBarVisibility(fview, True)
        GetScalarBar(flut, fview).Title = "bond strength density [N/m³, simulated]"
        GetScalarBar(flut, fview).WindowLocation = "Upper Right Corner"  # clear of the caption
        GetScalarBar(flut, fview).ComponentTitle = ""
        GetScalarBar(flut, fview).RangeLabelFormat = "%-#6.2g"
        scene["field_display"] = fd
        scene["field"] = field
        scene["field_slice"] = cut

    label = Text(Text="")
    ld = Show(label, view)
    ld.WindowLocation = "Upper Left Corner"
    ld.FontSize = 14
    ld.Color = [0.1, 0.1, 0.1]
    scene["label"] = label
    return scene


def rescale_to_data(scene, time):
    """Colour ranges of the bonds and the field slice from their data at `time`."""
    from paraview.simple import UpdatePipeline
    for source, display, array in (("tubes", "tubes_display", "F_BMax"),
                                   ("field_slice", "field_display", "bond_strength_density")):
        if source in scene:
            UpdatePipeline(time=time, proxy=scene[source])
            info = scene[source].GetCellDataInformation() if array == "F_BMax" else \
                scene[source].GetPointDataInformation()
            a = info.GetArray(array)
            if a is not None:
                lo, hi = a.GetRange()
                GetColorTransferFunction(array).RescaleTransferFunction(lo, max(hi, lo * 1.0001 + 1e-30))


def frame_particles(view, scene, time):
    """Frames the particles as they are at `time` (a breaking test: the tablet on its side)."""
    from paraview.simple import UpdatePipeline
    UpdatePipeline(time=time, proxy=scene["particles"])
    x0, x1, y0, y1, z0, z1 = scene["particles"].GetDataInformation().GetBounds()
    centre = [0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)]
    size = max(x1 - x0, z1 - z0)
    view.CameraFocalPoint = centre
    # Slightly from above: the platens, flat discs, show as ellipses rather than edge-on lines.
    view.CameraPosition = [centre[0], centre[1] - 6.0 * size, centre[2] + 1.6 * size]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    aspect = view.ViewSize[0] / float(view.ViewSize[1])
    view.CameraParallelScale = 0.75 * max(size / aspect, z1 - z0)  # room for the platens


def rescale_particles_to_data(scene, array, time, from_zero=False):
    """The particles' colour range from their data at `time` (from 0 with from_zero, for counts
    such as bonds per particle); a count or label gets whole-number labels, one per value up to
    16 values, so nothing saturates."""
    from paraview.simple import UpdatePipeline
    UpdatePipeline(time=time, proxy=scene["particles"])
    a = scene["particles"].GetPointDataInformation().GetArray(array)
    if a is None:
        return
    lo, hi = a.GetRange()
    lo = 0.0 if from_zero else lo
    hi = max(hi, lo + 1.0)
    lut = GetColorTransferFunction(array)
    lut.RescaleTransferFunction(lo, hi)
    if array in INTEGER_ARRAYS:
        whole_number_labels(GetScalarBar(lut, GetActiveViewOrCreate("RenderView")), lo, hi)


def whole_number_labels(bar, lo, hi):
    """A count's or label's bar from lo to hi: one label per whole number up to 16 values, else
    about eight, so no label repeats a rounded value."""
    step = 1 if hi - lo <= 16 else int(np.ceil((hi - lo) / 8.0))
    bar.UseCustomLabels = 1
    bar.CustomLabels = [float(v) for v in range(int(lo), int(hi) + 1, step)]
    bar.AddRangeLabels = 1
    integer_labels(bar)


def breaking_label(run_dir):
    """The first test's orientation and breaking force, from summary.json."""
    path = os.path.join(run_dir, "summary.json")
    tests = read_json(path).get("breaking_tests", []) if os.path.exists(path) else []
    if not tests:
        return "diametral test"
    t = tests[0]
    return "test at %g°, breaking force %.1f N (press-equivalent), %d bonds broken, %d " \
        "fragment(s)" % (t["orientation_deg"], t["breaking_force_N"], t["bonds_broken"],
                         t["fragments"])


def frame_bed(view, run_dir, time, scene):
    """Frames the bed at `time` from the oblique camera: the die's width and the height up to the
    upper punch."""
    radius, height = die_size(run_dir)
    curve = PressCurve(run_dir)
    top = float(np.interp(time, curve.t, curve.z)) if curve.ok and time >= curve.t[0] else height
    oblique_camera(view, radius, 0.0, top)
    set_punch_cut(scene, run_dir, time)
    if "field_clip" in scene:  # the field inside the tablet only
        scene["field_clip"].ClipType.Length = [2 * radius, 2 * radius, top]


# The cut-away seen from the −y side, turned 30° about the axis and 22° above the punch faces.
OBLIQUE_AZIMUTH_DEG, OBLIQUE_ELEVATION_DEG = 30.0, 22.0


def oblique_camera(view, radius, z0, z1, margin=1.08):
    """Parallel projection from the oblique direction, framing the far half of the cylinder of the
    die's radius between heights z0 and z1 (the half the cut-away keeps), with a margin and room
    at the right for the colour bars."""
    az, el = np.radians(OBLIQUE_AZIMUTH_DEG), np.radians(OBLIQUE_ELEVATION_DEG)
    direction = np.array([-np.sin(az) * np.cos(el), -np.cos(az) * np.cos(el), np.sin(el)])
    # On screen the kept half spans from its bottom rim's nearest point, R·sin(az)·sin(el) below
    # the cut's lower edge, to the far rim of the top, R·sin(el) above the cut's upper edge: the
    # focal point is raised (along z, which projects straight up) to the middle of that span.
    centre = np.array([0.0, 0.0, 0.5 * (z0 + z1) +
                       0.5 * radius * np.tan(el) * (1.0 - np.sin(az))])
    view.CameraFocalPoint = list(centre)
    view.CameraPosition = list(centre + 10.0 * max(radius, z1 - z0) * direction)
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    h = (z1 - z0) * np.cos(el) + radius * np.sin(el) * (1.0 + np.sin(az))
    aspect = view.ViewSize[0] / float(view.ViewSize[1])
    view.CameraParallelScale = 0.5 * margin * max(1.25 * 2.0 * radius / aspect, h)


def set_punch_cut(scene, run_dir, time):
    """Moves the spheres' cut to the upper punch's face at `time` (above everything before the
    punch comes down)."""
    curve = PressCurve(run_dir)
    top = float(np.interp(time, curve.t, curve.z)) if curve.ok and time >= curve.t[0] else 1.0
    scene["punch_cut"].ClipType.Origin = [0.0, 0.0, top]


def die_size(run_dir):
    """(die radius, height to frame) from the resolved config and the summary [m]."""
    import tomllib
    radius, height = 4.5e-3, 7e-3
    config = os.path.join(run_dir, "config.resolved.toml")
    if os.path.exists(config):
        with open(config, "rb") as f:
            die = tomllib.load(f).get("die", {})
        radius = 0.5 * die.get("diameter", 2 * radius)
        height = die.get("depth", height)
    summary = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary):
        s = read_json(summary)
        height = max(height, s.get("fill_height_m", 0.0), s.get("upper_punch_start_m", 0.0))
    return radius, height


def place_camera(view, run_dir):
    """A side view of the die from −y, framing its diameter and the bed's height."""
    radius, height = die_size(run_dir)
    view.CameraFocalPoint = [0.0, 0.0, 0.5 * height]
    view.CameraPosition = [0.0, -6.0 * max(radius, height), 0.55 * height]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 0.62 * max(2 * radius, height)
    return radius, height
