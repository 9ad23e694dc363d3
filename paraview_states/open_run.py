"""open_run.py — opens a run directory in ParaView with the tablet state (tablet.pvsm).

In the GUI (one line; viz/paraview loads the OpenVDB plugin):
    TABLETSIM_RUN=runs/paper_tablet viz/paraview --script=paraview_states/open_run.py
    (TABLETSIM_EVENT=end_of_cycle or TABLETSIM_TIME=0.5 to open at another instant)
Offscreen, to an image (checks that every source found its data):
    viz/pvbatch paraview_states/open_run.py RUN_DIR [--png OUT.png] [--event NAME | --time T]
                [--state OTHER.pvsm]
It opens at max compression unless told otherwise, with tablet.pvsm; at an event of a breaking
test (test_start, peak_force, broken, test_end: the first test's) with breaking.pvsm, the tablet
between its platens coloured by fragment. The time range, clip boxes, camera of the breaking view
and colour ranges come from the run, not from the run the state was made from.
"""
import argparse
import os
import sys


def _here():
    """This file's directory; the GUI's --script runs the file without __file__."""
    try:
        return os.path.dirname(os.path.abspath(__file__))
    except NameError:
        viz = os.environ.get("TABLETSIM_VIZ_DIR")  # (exported by viz/paraview)
        if viz:
            return os.path.join(os.path.dirname(viz), "paraview_states")
        return os.path.abspath("paraview_states")


HERE = _here()
VIZ = os.path.join(os.path.dirname(HERE), "viz")
PLUGIN = os.path.join(VIZ, "plugins", "tabletsim_vdb_reader.py")
sys.path.insert(0, VIZ)


def default_state(event):
    """breaking.pvsm at a breaking test's event, tablet.pvsm otherwise."""
    import tabletsim_scene as ts
    return os.path.join(HERE, "breaking.pvsm" if event in ts.TEST_EVENTS else "tablet.pvsm")


def open_run(run_dir, state, event="max_compression", at_time=None):
    from paraview.simple import GetSources, LoadPlugin, LoadState
    if not os.path.exists(os.path.join(run_dir, "particles.pvd")):
        sys.exit("open_run.py: %s has no particles.pvd; point TABLETSIM_RUN (or the argument) at "
                 "a run directory written with output.frames = true" % run_dir)
    if os.path.basename(state) == "breaking.pvsm" and \
            not os.path.exists(os.path.join(run_dir, "breaking.csv")):
        sys.exit("open_run.py: %s has no breaking test (no breaking.csv), which breaking.pvsm "
                 "shows; run it with [breaking_test] enabled = true, or open another event"
                 % run_dir)
    LoadPlugin(PLUGIN, remote=False, ns=globals())
    LoadState(state, data_directory=os.path.abspath(run_dir), restrict_to_data_directory=True)
    # A state whose files are missing loads an empty scene without an error: check that every
    # reader points into the run directory at an existing file, and that particles are there.
    root = os.path.realpath(run_dir)
    missing = []
    for (name, _), source in GetSources().items():
        if not hasattr(source, "FileName"):
            continue
        files = source.FileName  # (one name, or a list for the CSV reader)
        files = str(files) if isinstance(files, str) else str(list(files)[0])
        path = os.path.realpath(files)
        if not (path.startswith(root + os.sep) and os.path.exists(path)):
            missing.append("%s (%s)" % (name, source.FileName))
        elif path.endswith("particles.pvd"):
            source.UpdatePipeline()
            if source.GetDataInformation().GetNumberOfPoints() == 0:
                missing.append("%s (no particles)" % name)
    fit_clips(run_dir)
    t = show_time(run_dir, event, at_time)
    if os.path.basename(state) == "breaking.pvsm":
        frame_tablet(t)
    return missing


def frame_tablet(t):
    """The breaking view's camera on the tablet as it is at t (where the run laid it)."""
    import tabletsim_scene as ts
    from paraview.simple import GetRenderViews, GetSources, Render
    particles = [s for s in GetSources().values()
                 if str(getattr(s, "FileName", "")).endswith("particles.pvd")]
    for view in GetRenderViews():
        ts.frame_particles(view, {"particles": particles[0]}, t)
        view.CameraParallelScale *= 1.35  # (room for the colour bars above and below)
        Render(view)


def fit_clips(run_dir):
    """The state's box clips (the field's die interior) sized to this run's die."""
    import tabletsim_scene as ts
    from paraview.simple import GetSources
    radius, height = ts.die_size(run_dir)
    for (_, _), source in GetSources().items():
        clip = getattr(source, "ClipType", None)
        if clip is not None and clip.GetXMLName() == "Box":
            clip.Position = [-radius, -radius, 0.0]
            clip.Length = [2 * radius, 2 * radius, height]


def show_time(run_dir, event, at_time):
    """Moves every view to an event (events.json) or a time and fits colour ranges and the map's
    camera. The state keeps the time range of the run it was made from: the scene's range and the
    time keeper are set from this run's frames."""
    import tabletsim_scene as ts
    from paraview.simple import (GetAnimationScene, GetColorTransferFunction, GetRenderViews,
                                 GetScalarBar, GetTimeKeeper, Render)
    times = ts.frame_times(os.path.join(run_dir, "particles.pvd"))
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.StartTime, scene.EndTime = times[0], times[-1]
    if at_time is None:
        at_time = ts.event_time(run_dir, event, None)
        if at_time is None:
            sys.exit("open_run.py: %s has no event %r in events.json; give one of %s, or --time"
                     % (run_dir, event, ", ".join(ts.event_names(run_dir)) or "none"))
    # (the frame at or before that instant: Snap To TimeSteps shows frames only)
    t = max([x for x in times if x <= at_time + 1e-12] or [times[0]])
    scene.AnimationTime = t
    GetTimeKeeper().Time = t
    for view in GetRenderViews():
        for rep in view.Representations:
            array = getattr(rep, "ColorArrayName", None)
            if not (rep.Visibility and array and array[1]):
                continue
            rep.RescaleTransferFunctionToDataRange(False, True)
            if array[1] in ts.INTEGER_ARRAYS:  # counts: from 0 to the largest, whole numbers
                lut = GetColorTransferFunction(array[1])
                hi = max(1.0, lut.RGBPoints[-4])
                lut.RescaleTransferFunction(0.0, hi)
                ts.whole_number_labels(GetScalarBar(lut, view), 0.0, hi)
        if view.InteractionMode == "2D":
            view.ResetCamera()
        Render(view)
    return t


def main():
    if "TABLETSIM_RUN" in os.environ and len(sys.argv) <= 1:  # the GUI's --script
        at = os.environ.get("TABLETSIM_TIME")
        event = os.environ.get("TABLETSIM_EVENT", "max_compression")
        empty = open_run(os.environ["TABLETSIM_RUN"], default_state(event), event,
                         float(at) if at else None)
        if empty:
            print("open_run.py: no data for %s" % ", ".join(empty))
        shot = os.environ.get("TABLETSIM_SCREENSHOT")  # (for tests of the GUI path)
        if shot:
            from paraview.simple import GetActiveView, GetLayout, SaveScreenshot
            SaveScreenshot(shot, GetLayout(GetActiveView()), ImageResolution=[1600, 800])
        return
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("--png")
    p.add_argument("--event", default="max_compression", help="an event of events.json")
    p.add_argument("--time", type=float, help="a simulated time [s] (instead of --event)")
    p.add_argument("--state", help="a state file (default: tablet.pvsm, or breaking.pvsm at a "
                   "breaking test's event)")
    a = p.parse_args()
    empty = open_run(a.run_dir, a.state or default_state(a.event), a.event, a.time)
    if empty:
        sys.exit("open_run.py: the state found no data for %s in %s"
                 % (", ".join(empty), a.run_dir))
    if a.png:
        from paraview.simple import GetLayout, GetActiveView, SaveScreenshot
        SaveScreenshot(a.png, GetLayout(GetActiveView()), ImageResolution=[1600, 800])
        print(a.png)


main()
