"""movie.py — an MP4 of a run's fill and compaction, rendered offscreen.

    xvfb-run -a -s "-screen 0 1920x1080x24 -noreset" pvbatch --force-offscreen-rendering \
        viz/movie.py RUN_DIR OUT.mp4 [--fps 20] [--width 1280 --height 720] [--every 1]

One movie frame per particle frame of the run (or every n-th), framing the whole fill (the
pellets falling from the top of the generation region) and the punch coming down: the die cut
away along its axis and seen from above the cut, the punches solid; during the fill the spheres
coloured by speed, during the compaction by bonds per particle, bonds as tubes coloured by F_BMax
(one colour range for the whole movie, from max compression); the time, punch position, punch
force (press-equivalent) and bond count in the corner, and an inset of the force against the
punch position with the frame's point marked. Needs ffmpeg; keeps the PNG frames in OUT_frames/
with --keep-frames.
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tabletsim_scene as ts  # noqa: E402
from paraview.simple import Render, SaveScreenshot  # noqa: E402


def fill_speed_range(scene, fill_times):
    """(0, the highest speed over the fill's frames) for the speed colours [m/s], and the top of
    the highest pellet in each of those frames [m]."""
    from paraview.simple import UpdatePipeline
    highest, tops = 1e-3, {}
    for t in fill_times:
        UpdatePipeline(time=t, proxy=scene["particles"])
        info = scene["particles"].GetDataInformation()
        tops[t] = info.GetBounds()[5] + 0.5e-3
        a = scene["particles"].GetPointDataInformation().GetArray("velocity")
        if a is not None:
            highest = max(highest, a.GetRange(-1)[1])
    return (0.0, highest), tops


def colour_particles(scene, view, what, speed_range, peak):
    """The spheres by speed (the fill: |velocity|) or by bonds per particle (the compaction, its
    range up to the most bonds at max compression), with only that colour bar shown."""
    from paraview.simple import ColorBy, GetColorTransferFunction, GetScalarBar
    gd = scene["particles_display"]
    speed_lut = GetColorTransferFunction("velocity")
    if what == "speed":
        ColorBy(gd, ("POINTS", "velocity", "Magnitude"))
        speed_lut.ApplyPreset("Cool to Warm", True)
        speed_lut.VectorMode = "Magnitude"
        speed_lut.AutomaticRescaleRangeMode = "Never"
        speed_lut.RescaleTransferFunction(*speed_range)
        bar = GetScalarBar(speed_lut, view)
        bar.Title = ts.PARTICLE_TITLES["speed"]
        bar.ComponentTitle = ""
        bar.RangeLabelFormat = "%-#6.2g"
        bar.WindowLocation = "Lower Left Corner"  # clear of the caption
    else:
        ColorBy(gd, ("POINTS", "bonds"))
        ts.rescale_particles_to_data(scene, "bonds", peak, from_zero=True)
    gd.SetScalarBarVisibility(view, True)
    GetScalarBar(speed_lut, view).Visibility = 1 if what == "speed" else 0
    GetScalarBar(GetColorTransferFunction("bonds"), view).Visibility = 0 if what == "speed" else 1


class Inset:
    """The force against the punch position (press-equivalent kN), the frame's point marked."""

    def __init__(self, curve, width, height):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        self.plt = plt
        self.curve = curve
        self.size = (width / 4.2 / 100.0, height / 3.6 / 100.0)  # inches at 100 dpi

    def draw(self, t, path):
        import numpy as np
        plt, c = self.plt, self.curve
        fig, ax = plt.subplots(figsize=self.size, dpi=100, constrained_layout=True)
        if c.ok:
            ax.plot(1e3 * c.z, c.force, color="0.55", lw=1)
            if t >= c.t[0]:
                ax.plot(1e3 * np.interp(t, c.t, c.z), np.interp(t, c.t, c.force), "o",
                        color="#d62728", ms=6)
            ax.invert_xaxis()  # the punch travels down: position falls to the right
        ax.set_xlabel("punch position [mm]", fontsize=8)
        ax.set_ylabel("upper punch force\n[kN, press-equiv.]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title("filling the die" if not c.ok or t < c.t[0] else "force–position",
                     fontsize=8)
        fig.savefig(path, dpi=100)
        plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("out")
    p.add_argument("--fps", type=int, default=20)
    p.add_argument("--width", type=int, default=1280)
    p.add_argument("--height", type=int, default=720)
    p.add_argument("--every", type=int, default=1, help="use every n-th particle frame")
    p.add_argument("--keep-frames", action="store_true")
    a = p.parse_args()
    if a.width % 2 or a.height % 2:
        sys.exit("movie.py: --width %d --height %d: H.264 needs even sizes; use e.g. 1280x720"
                 % (a.width, a.height))
    pvd = os.path.join(a.run_dir, "particles.pvd")
    if not os.path.exists(pvd):
        sys.exit("movie.py: %s has no particles.pvd; is it a run directory written with "
                 "output.frames = true?" % a.run_dir)
    if shutil.which("ffmpeg") is None:
        sys.exit("movie.py: ffmpeg not found; install it with: apt-get install ffmpeg")
    times = ts.frame_times(pvd)[:: max(1, a.every)]
    start = time.time()

    view = ts.setup_view(a.width, a.height)
    scene = ts.build_scene(a.run_dir, view)
    curve = ts.PressCurve(a.run_dir)
    radius, height = ts.die_size(a.run_dir)
    peak = ts.event_time(a.run_dir, "max_compression", times[-1])
    ts.rescale_to_data(scene, peak)  # one F_BMax colour range for the movie
    compaction = curve.t[0] if curve.ok else float("inf")
    fill_times = [t for t in times if t < compaction]
    speed, tops = fill_speed_range(scene, fill_times)
    frames = os.path.splitext(a.out)[0] + "_frames"
    os.makedirs(frames, exist_ok=True)
    inset = Inset(curve, a.width, a.height)
    colour = None
    for k, t in enumerate(times):
        view.ViewTime = t
        wanted = "speed" if t < compaction else "bonds"
        if wanted != colour:
            colour_particles(scene, view, wanted, speed, peak)
            colour = wanted
        # The whole fill in view, closing in as the pellets settle; then the die up to the
        # punch's start, so the punch is seen coming down.
        top = tops.get(t, height) if t < compaction else height
        ts.oblique_camera(view, radius, 0.0, max(height, top))
        ts.set_punch_cut(scene, a.run_dir, t)
        scene["label"].Text = "%s — %s" % (ts.run_name(a.run_dir), curve.label(t))
        Render(view)
        SaveScreenshot(os.path.join(frames, "frame_%05d.png" % k), view,
                       ImageResolution=[a.width, a.height])
        inset.draw(t, os.path.join(frames, "inset_%05d.png" % k))
    # The inset in the upper left corner, below the caption (the die stands in the middle).
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", str(a.fps), "-i",
                    os.path.join(frames, "frame_%05d.png"), "-framerate", str(a.fps), "-i",
                    os.path.join(frames, "inset_%05d.png"), "-filter_complex",
                    "[0][1]overlay=%d:%d" % (a.width // 80, a.height // 18),
                    "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18", a.out], check=True)
    if not a.keep_frames:
        shutil.rmtree(frames)
    print("%s: %d frames, %.1f s to render" % (a.out, len(times), time.time() - start))


if __name__ == "__main__":
    main()
