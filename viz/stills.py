"""stills.py — still images of a run at max compression (or another event), offscreen.

    xvfb-run -a -s "-screen 0 1920x1080x24 -noreset" pvbatch --force-offscreen-rendering \
        viz/stills.py RUN_DIR OUT_DIR [--event max_compression] [--width 1600 --height 1000]

Writes OUT_DIR/tablet_<event>.png (the die cut away along its axis and seen from above the cut,
the near half removed: spheres coloured by bonds per particle, and in front of them the bonds,
tubes coloured by F_BMax, of a slab one diameter deep whose spheres are left out; the punches
solid half discs), bonds_<event>.png (the bond network alone) and, when the run has fields, field_<event>.png (a slice of the bond-strength
density through the axis). At an event of
a breaking test (test_start, peak_force, broken, test_end: the first test's) the spheres are
coloured by fragment, the bonds broken since the frame before drawn red, and the view frames the
tablet between its platens.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tabletsim_scene as ts  # noqa: E402
from paraview.simple import Hide, Render, SaveScreenshot  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("out_dir")
    p.add_argument("--event", default="max_compression")
    p.add_argument("--width", type=int, default=1600)
    p.add_argument("--height", type=int, default=1000)
    p.add_argument("--color", help="particle array to colour by (default: bonds; fragment at a "
                   "breaking test's events)")
    a = p.parse_args()
    testing = a.event in ts.TEST_EVENTS
    if not os.path.exists(os.path.join(a.run_dir, "particles.pvd")):
        sys.exit("stills.py: %s has no particles.pvd; is it a run directory written with "
                 "output.frames = true?" % a.run_dir)
    times = ts.frame_times(os.path.join(a.run_dir, "particles.pvd"))
    t = ts.event_time(a.run_dir, a.event, times[-1])
    os.makedirs(a.out_dir, exist_ok=True)

    view = ts.setup_view(a.width, a.height)
    color = a.color or ("fragment" if testing else "bonds")
    scene = ts.build_scene(a.run_dir, view, color_particles_by=color, show_field=not testing,
                           show_broken=testing, slab=not testing)
    view.ViewTime = t
    if testing:
        ts.frame_particles(view, scene, t)
        ts.rescale_particles_to_data(scene, color, t)
        scene["label"].Text = "%s: %s" % (a.event.replace("_", " "), ts.breaking_label(a.run_dir))
    else:
        ts.frame_bed(view, a.run_dir, t, scene)
        if color in ts.INTEGER_ARRAYS:
            ts.rescale_particles_to_data(scene, color, t, from_zero=True)
        scene["label"].Text = "%s — %s: %s" % (ts.run_name(a.run_dir), a.event.replace("_", " "),
                                               ts.PressCurve(a.run_dir).label(t))
    ts.rescale_to_data(scene, t)
    written = []

    def shot(name):
        path = os.path.join(a.out_dir, "%s_%s.png" % (name, a.event))
        Render(view)
        SaveScreenshot(path, view, ImageResolution=[a.width, a.height])
        written.append(path)

    field = scene.get("field_slice")
    if field:
        Hide(field, view)
    shot("tablet")
    Hide(scene["punch_cut"], view)
    scene["particles_display"].SetScalarBarVisibility(view, False)
    if "tubes" in scene:
        shot("bonds")
    if field:
        from paraview.simple import Show
        if "tubes" in scene:
            Hide(scene["tubes"], view)
        scene["particles_display"].SetScalarBarVisibility(view, False)
        Show(field, view)
        scene["field_display"].SetScalarBarVisibility(view, True)
        shot("field")
    for w in written:
        print(w)


if __name__ == "__main__":
    main()
