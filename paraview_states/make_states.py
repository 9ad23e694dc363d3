"""make_states.py — regenerates the shipped states from run directories (maintainers only).

    viz/pvbatch paraview_states/make_states.py [RUN_DIR] [--breaking BREAKING_RUN_DIR]

tablet.pvsm (from RUN_DIR) has three views: the cut-away die with particles as sphere glyphs sized
by radius (coloured by bonds per particle) and bonds as tubes coloured by F_BMax; a slice of the
bond-strength density through the axis (camera linked to the first); the (r, h) map of the mean
bond strength mirrored about the axis.
breaking.pvsm (from a run with a breaking test) has two: the tablet between the platens, cut
through its mid-plane, its spheres coloured by fragment, its bonds by F_BMax and the bonds broken
since the frame before in red; and the platen force of every test against time (breaking.csv).
States store absolute paths; open_run.py re-points them at any run directory.
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "viz"))
import tabletsim_scene as ts  # noqa: E402
from paraview.simple import (AddCameraLink, AssignViewToLayout, ColorBy, CreateView, CSVReader,  # noqa: E402
                             GetColorTransferFunction, GetLayout, GetScalarBar, GetTimeKeeper,
                             PVDReader, ResetSession, SaveState, Show)


def tablet_state(run_dir):
    view = ts.setup_view(800, 800)
    field_view = CreateView("RenderView")
    field_view.OrientationAxesVisibility = 0
    map_view = CreateView("RenderView")
    map_view.InteractionMode = "2D"
    map_view.OrientationAxesVisibility = 0
    layout = GetLayout(view)
    layout.SplitHorizontal(0, 0.34)
    AssignViewToLayout(view=field_view, layout=layout, hint=2)
    layout.SplitHorizontal(2, 0.5)
    AssignViewToLayout(view=map_view, layout=layout, hint=6)
    scene = ts.build_scene(run_dir, view, show_field=True, field_view=field_view)
    ts.place_camera(view, run_dir)
    ts.place_camera(field_view, run_dir)
    AddCameraLink(view, field_view, "die_cameras")
    maps = PVDReader(FileName=os.path.join(run_dir, "rh_maps.pvd"))
    md = Show(maps, map_view)
    md.SetRepresentationType("Slice")
    ColorBy(md, ("POINTS", "mean_bond_strength"))
    lut = GetColorTransferFunction("mean_bond_strength")
    lut.ApplyPreset("Inferno (matplotlib)", True)
    md.SetScalarBarVisibility(map_view, True)
    bar = GetScalarBar(lut, map_view)
    bar.Title = "mean bond strength F_BMax [N]"
    bar.ComponentTitle = ""
    bar.RangeLabelFormat = "%-#6.2g"
    map_view.ResetCamera()
    SaveState(os.path.join(HERE, "tablet.pvsm"))
    print(os.path.join(HERE, "tablet.pvsm"))


def breaking_state(run_dir):
    view = ts.setup_view(900, 800)
    chart = CreateView("XYChartView")
    layout = GetLayout(view)
    layout.SplitHorizontal(0, 0.56)
    AssignViewToLayout(view=chart, layout=layout, hint=2)
    t = ts.event_time(run_dir, "broken") or ts.event_time(run_dir, "test_end")
    GetTimeKeeper().Time = t  # (the fragments exist in the test's frames only)
    scene = ts.build_scene(run_dir, view, color_particles_by="fragment", show_broken=True,
                           slab=False)
    view.ViewTime = t
    ts.frame_particles(view, scene, t)
    # Both bars across the view, below and above the tablet (open_run.frame_tablet leaves room).
    fragments = GetScalarBar(GetColorTransferFunction("fragment"), view)
    fragments.Title = "fragment (0 = the heaviest piece)"
    bonds = GetScalarBar(GetColorTransferFunction("F_BMax"), view)
    for bar, where in ((fragments, "Lower Center"), (bonds, "Upper Center")):
        bar.Orientation = "Horizontal"
        bar.WindowLocation = where
    curve = CSVReader(FileName=[os.path.join(run_dir, "breaking.csv")])
    cd = Show(curve, chart)
    cd.UseIndexForXAxis = 0
    cd.XArrayName = "t"
    cd.SeriesVisibility = ["platen_force_press_N"]
    cd.SeriesLabel = ["platen_force_press_N", "platen force"]
    cd.SeriesColor = ["platen_force_press_N", "0.84", "0.15", "0.16"]
    cd.SeriesLineThickness = ["platen_force_press_N", "2"]
    chart.LeftAxisTitle = "platen force [N, press-equivalent]"
    chart.BottomAxisTitle = "time [s]: the tests one after another"
    chart.LeftAxisTitleFontSize = chart.BottomAxisTitleFontSize = 14
    chart.LeftAxisLabelFontSize = chart.BottomAxisLabelFontSize = 12
    chart.ShowLegend = 0
    SaveState(os.path.join(HERE, "breaking.pvsm"))
    print(os.path.join(HERE, "breaking.pvsm"))


def main():
    import argparse
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir", nargs="?", help="a run, for tablet.pvsm")
    p.add_argument("--breaking", help="a run with a breaking test, for breaking.pvsm")
    a = p.parse_args()
    if not (a.run_dir or a.breaking):
        p.error("give a run directory (tablet.pvsm), --breaking RUN (breaking.pvsm) or both")
    if a.run_dir:
        tablet_state(os.path.abspath(a.run_dir))
    if a.breaking:
        if a.run_dir:
            ResetSession()
        breaking_state(os.path.abspath(a.breaking))


if __name__ == "__main__":
    main()
