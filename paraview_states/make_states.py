"""make_states.py — regenerates tablet.pvsm from any run directory (maintainers only).

    viz/pvbatch paraview_states/make_states.py RUN_DIR

The state has three views: the cut-away die with particles as sphere glyphs sized by radius
(coloured by bonds per particle) and bonds as tubes coloured by F_BMax; a slice of the
bond-strength density through the axis (camera linked to the first); the (r, h) map of the mean
bond strength mirrored about the axis.
States store absolute paths; open_run.py re-points them at any run directory.
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "viz"))
import tabletsim_scene as ts  # noqa: E402
from paraview.simple import (AddCameraLink, AssignViewToLayout, ColorBy, CreateLayout, CreateView,  # noqa: E402
                             GetColorTransferFunction, GetLayout, GetScalarBar, PVDReader, SaveState,
                             Show)


def main():
    run_dir = os.path.abspath(sys.argv[1])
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


if __name__ == "__main__":
    main()
