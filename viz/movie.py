"""movie.py — an MP4 of a run's fill and compaction, rendered offscreen.

    xvfb-run -a -s "-screen 0 1920x1080x24 -noreset" pvbatch --force-offscreen-rendering \
        viz/movie.py RUN_DIR OUT.mp4 [--fps 20] [--width 1280 --height 720] [--every 1]

One movie frame per particle frame of the run (or every n-th): the die cut away along its axis,
spheres coloured by bonds per particle, bonds as tubes coloured by F_BMax (one colour range for
the whole movie, from max compression), the time, punch position, punch force and bond count in
the corner. Needs ffmpeg; keeps the PNG frames in OUT_frames/ with --keep-frames.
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
    ts.place_camera(view, a.run_dir)
    peak = ts.event_time(a.run_dir, "max_compression", times[-1])
    ts.rescale_to_data(scene, peak)  # one F_BMax colour range for the movie
    curve = ts.PressCurve(a.run_dir)
    frames = os.path.splitext(a.out)[0] + "_frames"
    os.makedirs(frames, exist_ok=True)
    for k, t in enumerate(times):
        view.ViewTime = t
        scene["label"].Text = curve.label(t)
        Render(view)
        SaveScreenshot(os.path.join(frames, "frame_%05d.png" % k), view,
                       ImageResolution=[a.width, a.height])
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", str(a.fps), "-i",
                    os.path.join(frames, "frame_%05d.png"), "-c:v", "libx264", "-pix_fmt",
                    "yuv420p", "-crf", "18", a.out], check=True)
    if not a.keep_frames:
        shutil.rmtree(frames)
    print("%s: %d frames, %.1f s to render" % (a.out, len(times), time.time() - start))


if __name__ == "__main__":
    main()
