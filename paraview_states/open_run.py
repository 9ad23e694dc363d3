"""open_run.py — opens a run directory in ParaView with the tablet state (tablet.pvsm).

In the GUI (one line; viz/paraview loads the OpenVDB plugin):
    TABLETSIM_RUN=runs/paper_tablet viz/paraview --script=paraview_states/open_run.py
Offscreen, to an image (checks that every source found its data):
    viz/pvbatch paraview_states/open_run.py RUN_DIR [--png OUT.png] [--state OTHER.pvsm]
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PLUGIN = os.path.join(HERE, "..", "viz", "plugins", "tabletsim_vdb_reader.py")


def open_run(run_dir, state):
    from paraview.simple import GetSources, LoadPlugin, LoadState
    if not os.path.exists(os.path.join(run_dir, "particles.pvd")):
        sys.exit("open_run.py: %s has no particles.pvd; point TABLETSIM_RUN (or the argument) at "
                 "a run directory written with output.frames = true" % run_dir)
    LoadPlugin(PLUGIN, remote=False, ns=globals())
    LoadState(state, data_directory=os.path.abspath(run_dir), restrict_to_data_directory=True)
    # A state whose files are missing loads an empty scene without an error: check that every
    # reader points into the run directory at an existing file, and that particles are there.
    root = os.path.realpath(run_dir)
    missing = []
    for (name, _), source in GetSources().items():
        if not hasattr(source, "FileName"):
            continue
        path = os.path.realpath(str(source.FileName))
        if not (path.startswith(root + os.sep) and os.path.exists(path)):
            missing.append("%s (%s)" % (name, source.FileName))
        elif path.endswith("particles.pvd"):
            source.UpdatePipeline()
            if source.GetDataInformation().GetNumberOfPoints() == 0:
                missing.append("%s (no particles)" % name)
    show_event(run_dir, "max_compression")
    return missing


def show_event(run_dir, event):
    """Moves the animation to an event (events.json) and fits colour ranges and the map's camera."""
    sys.path.insert(0, os.path.join(HERE, "..", "viz"))
    import tabletsim_scene as ts
    from paraview.simple import GetAnimationScene, GetRenderViews, Render
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    times = ts.frame_times(os.path.join(run_dir, "particles.pvd"))
    scene.AnimationTime = ts.event_time(run_dir, event, times[-1])
    for view in GetRenderViews():
        for rep in view.Representations:
            array = getattr(rep, "ColorArrayName", None)
            if rep.Visibility and array and array[1] and array[1] != "bonds":
                rep.RescaleTransferFunctionToDataRange(False, True)
        if view.InteractionMode == "2D":
            view.ResetCamera()
        Render(view)


def main():
    if "TABLETSIM_RUN" in os.environ and len(sys.argv) <= 1:  # the GUI's --script
        empty = open_run(os.environ["TABLETSIM_RUN"], os.path.join(HERE, "tablet.pvsm"))
        if empty:
            print("open_run.py: no data for %s" % ", ".join(empty))
        return
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("--png")
    p.add_argument("--state", default=os.path.join(HERE, "tablet.pvsm"))
    a = p.parse_args()
    empty = open_run(a.run_dir, a.state)
    if empty:
        sys.exit("open_run.py: the state found no data for %s in %s"
                 % (", ".join(empty), a.run_dir))
    if a.png:
        from paraview.simple import GetLayout, GetActiveView, SaveScreenshot
        SaveScreenshot(a.png, GetLayout(GetActiveView()), ImageResolution=[1600, 800])
        print(a.png)


main()
