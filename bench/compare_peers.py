#!/usr/bin/python3
"""bench/compare_peers.py — the same die compaction in tabletsim, LIGGGHTS and LAMMPS, side by side.

For each N: bench_die builds and settles one bed and writes it as a LAMMPS data file; every code
presses that bed with the same punch motion, law (linear spring, plastic/viscous normal
dissipation with e = 0.316, Coulomb friction with tangential history), gravity, time step and
number of steps; tabletsim also runs its own Eq. 1 law. Prints one line per (N, threads):
particle-steps/s of each code and our ratio to the better peer, and checks that the punch forces
agree. Installs the Debian packages liggghts, lammps and openmpi-bin if missing (as root, or
through sudo).

  bench/compare_peers.py [--build build] [--out build/bench_compare] [--sizes 616,20000,200000]
                         [--threads 1,2] [--repeat 3]

Each timing is the best of --repeat rounds, each round running every code on every thread count
once (this machine's speed drifts by tens of per cent within minutes, so a slow stretch falls on
all codes and thread counts alike); N ≥ 100000 runs one round. After an N's rows, one line per
further thread count gives each code's speed-up over the first count, from the same rounds.
Each round also runs one one-thread tabletsim pinned to each core of the largest team at once:
the sum of their rates is what the cores can give together, and the line after the rows says
what share of it tabletsim's team reaches (one thread's rate, and so the speed-up, depends on
which core it lands on where the cores' speeds differ). Every code's one-thread runs of a round
are kept on that round's fastest core. compare.json keeps every run's rate besides the best.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DT = 5e-7            # s, the same fixed step in every code
SKIN = 1e-4          # m, neighbor skin (tabletsim's default 0.2 × the largest radius)
KN = 900.0           # N/m
RESTITUTION = math.sqrt(0.1)
# Steps per N: a slow press for the paper's bed, shorter runs for the big ones.
STEPS = {616: 20000, 20000: 4000, 200000: 1000}
FORCE_TOLERANCE = 0.25  # the peers' max punch forces within 25 % of ours


def ensure_packages():
    missing = [p for p, exe in (("liggghts", "liggghts"), ("lammps", "lmp"),
                                ("openmpi-bin", "mpirun")) if shutil.which(exe) is None]
    if not missing:
        return
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    print("installing Debian packages:", " ".join(missing), flush=True)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(sudo + ["apt-get", "install", "-y", "--no-install-recommends"] + missing,
                   check=True, env=env)


MEAN_MASS = 1530.0 * math.pi / 6 * (1.00e-3 ** 4 - 0.71e-3 ** 4) / (4 * (1.00e-3 - 0.71e-3))  # kg


def mean_pair_damping():
    """Viscous damping per unit effective mass [1/s] giving restitution e for the mean pair."""
    m_eff = MEAN_MASS / 2
    ln_e = math.log(RESTITUTION)
    zeta = -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)
    return 2 * zeta * math.sqrt(KN / m_eff)


def read_header(bed):
    with open(bed) as f:
        words = f.readline().split()
    return {words[i]: float(words[i + 1]) for i in range(3, len(words) - 1, 2)}


def write_punch_stl(path, radius, z):
    r = 1.2 * radius
    corners = [(-r, -r), (r, -r), (r, r), (-r, r)]
    with open(path, "w") as f:
        f.write("solid punch\n")
        for tri in ((0, 1, 2), (0, 2, 3)):
            f.write(" facet normal 0 0 -1\n  outer loop\n")
            for k in tri:
                f.write("   vertex %.9e %.9e %.9e\n" % (corners[k][0], corners[k][1], z))
            f.write("  endloop\n endfacet\n")
        f.write("endsolid punch\n")


def mpi(threads):
    if threads == 1:
        return []
    return ["mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "none",
            "-np", str(threads)]


def on_cores(cores):
    """A preexec_fn that keeps the child on `cores` (None: wherever the scheduler puts it)."""
    if cores is None:
        return None
    return lambda: os.sched_setaffinity(0, cores)


def run_peer(exe, script, variables, threads, log, cores=None):
    cmd = mpi(threads) + [exe, "-in", script, "-log", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    start = time.time()
    out = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=on_cores(cores))
    wall = time.time() - start
    with open(log, "w") as f:
        f.write(" ".join(cmd) + "\n" + out.stdout + out.stderr)
    if out.returncode != 0:
        raise RuntimeError("%s failed (exit %d); see %s" % (exe, out.returncode, log))
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on", out.stdout)
    forces = []
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0].isdigit():
            try:
                forces.append(float(parts[-1]))
            except ValueError:
                pass
    return {"loop_s": float(loop.group(1)), "process_s": wall,
            "upper_force_end_N": forces[-1], "upper_force_max_N": max(forces)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--sizes", default="616,20000,200000")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    out = args.out or os.path.join(args.build, "bench_compare")
    os.makedirs(out, exist_ok=True)
    ensure_packages()
    subprocess.run(["cmake", "--build", args.build, "--target", "bench_die"], check=True,
                   stdout=subprocess.DEVNULL)
    bench_die = os.path.join(args.build, "bench", "bench_die")
    damp = mean_pair_damping()
    rows = []
    print("viscous damping of the peers: %.4g 1/s × m_eff (restitution %.3f for the mean pair)"
          % (damp, RESTITUTION), flush=True)
    for n in [int(x) for x in args.sizes.split(",")]:
        bed = os.path.join(out, "bed%d.data" % n)
        if not os.path.exists(bed):
            t0 = time.time()
            info = subprocess.run([bench_die, "bed", str(n), bed], check=True,
                                  capture_output=True, text=True).stdout.strip()
            print("bed N=%d built in %.0f s: %s" % (n, time.time() - t0, info), flush=True)
        head = read_header(bed)
        steps = STEPS.get(n, max(1000, int(1.2e7 / n)))
        # Reach the bed's surface, then press 2 % of its height.
        travel = head["top"] - head["surface"] + 0.02 * head["top"]
        stl = os.path.join(out, "punch%d.stl" % n)
        write_punch_stl(stl, head["die_radius"], head["top"])
        peak_speed = travel * math.pi / 2 / (steps * DT)
        common = {"bed": bed, "dieR": head["die_radius"], "top": head["top"], "travel": travel,
                  "steps": steps, "dt": DT, "skin": SKIN, "damp": damp,
                  "thermo": max(1, steps // 20)}
        thread_counts = [int(x) for x in args.threads.split(",")]
        repeat = args.repeat if n < 100000 else 1

        def die_command(law, threads):
            return [bench_die, "run", bed, "--law", law, "--steps", str(steps), "--dt", str(DT),
                    "--travel", str(travel), "--threads", str(threads)]

        def ours(law, threads, cores=None):
            res = subprocess.run(die_command(law, threads), check=True, capture_output=True,
                                 text=True, preexec_fn=on_cores(cores))
            return json.loads(res.stdout)

        def best(runs, faster):
            return max(runs, key=faster)

        def ours_on_each_core(cores):
            """One one-thread run pinned to each of `cores`, all at once: each core's own rate
            while the others are busy too, which is what a team of len(cores) threads can use."""
            procs = [subprocess.Popen(die_command("linear", 1), stdout=subprocess.PIPE, text=True,
                                      preexec_fn=on_cores({c})) for c in cores]
            rates = []
            for proc in procs:
                stdout, _ = proc.communicate()
                if proc.returncode != 0:
                    raise RuntimeError("bench_die pinned to one core failed (exit %d)"
                                       % proc.returncode)
                rates.append(json.loads(stdout)["particle_steps_per_s"])
            return rates

        # Round by round, every code on every thread count once per round: a slow stretch of the
        # machine (its speed drifts by tens of per cent within minutes) then falls on all of them
        # alike, and on one thread as on two, so the two-over-one ratios compare like with like.
        codes = ("tabletsim_linear", "tabletsim_eq1", "liggghts", "lammps")
        runs = {threads: {code: [] for code in codes} for threads in thread_counts}
        # The cores of a team of the largest thread count, where the machine has them: their
        # rates side by side bound what that team can reach (this machine's two cores have run
        # up to 50 % apart, so one thread's rate depends on the core it lands on).
        team_cores = sorted(os.sched_getaffinity(0))[:max(thread_counts)]
        measure_cores = max(thread_counts) > 1 and len(team_cores) == max(thread_counts)
        core_rounds = []  # each round's per-core rates
        one_thread_cores = []  # the core each round's one-thread runs were kept on
        for _ in range(repeat):
            # Every code's one-thread runs of the round on the same core, the fastest of the
            # round's per-core runs: so that they compare like with like, and the speed-ups over
            # one thread are over the machine's best single core.
            one_core = None
            if measure_cores:
                core_rounds.append(ours_on_each_core(team_cores))
                one_core = {team_cores[core_rounds[-1].index(max(core_rounds[-1]))]}
                one_thread_cores.append(min(one_core))
            for threads in thread_counts:
                cores = one_core if threads == 1 else None
                for law in ("linear", "eq1"):
                    runs[threads]["tabletsim_" + law].append(ours(law, threads, cores))
                runs[threads]["liggghts"].append(run_peer(
                    "liggghts", os.path.join(ROOT, "bench/peers/die_liggghts.in"),
                    dict(common, punch=stl), threads,
                    os.path.join(out, "liggghts_%d_%d.log" % (n, threads)), cores))
                runs[threads]["lammps"].append(run_peer(
                    "lmp", os.path.join(ROOT, "bench/peers/die_lammps.in"), common, threads,
                    os.path.join(out, "lammps_%d_%d.log" % (n, threads)), cores))
        ps = n * steps
        rates = {}  # (threads, code) -> best particle-steps/s
        row_of = {}  # threads -> this N's row
        for threads in thread_counts:
            r = {"N": n, "threads": threads, "steps": steps, "travel_m": travel,
                 "peak_punch_speed_m_s": peak_speed}
            for law in ("linear", "eq1"):
                r["tabletsim_" + law] = best(runs[threads]["tabletsim_" + law],
                                             lambda x: x["particle_steps_per_s"])
            for peer in ("liggghts", "lammps"):
                r[peer] = best(runs[threads][peer], lambda x: -x["loop_s"])
            # Every run's rate, in run order, to show the spread behind the best.
            r["runs_particle_steps_per_s"] = {
                code: [x["particle_steps_per_s"] if "particle_steps_per_s" in x
                       else ps / x["loop_s"] for x in results]
                for code, results in runs[threads].items()}
            r["repeat"] = repeat
            ours_rate = r["tabletsim_linear"]["particle_steps_per_s"]
            eq1 = r["tabletsim_eq1"]["particle_steps_per_s"]
            lig = ps / r["liggghts"]["loop_s"]
            lmp = ps / r["lammps"]["loop_s"]
            rates.update({(threads, "tabletsim_linear"): ours_rate,
                          (threads, "tabletsim_eq1"): eq1,
                          (threads, "liggghts"): lig, (threads, "lammps"): lmp})
            top = max(lig, lmp)
            # The presses must load the bed (10 × its weight) and agree with each other.
            f_ours = r["tabletsim_linear"]["upper_force_max_N"]
            weight = n * MEAN_MASS * 9.81
            agree = f_ours > 10 * weight and all(
                abs(r[p]["upper_force_max_N"] - f_ours) <= FORCE_TOLERANCE * f_ours
                for p in ("liggghts", "lammps"))
            r.update(ratio_linear=ours_rate / top, ratio_eq1=eq1 / top, forces_agree=agree)
            rows.append(r)
            row_of[threads] = r
            print("N=%-7d threads=%d steps=%-6d tabletsim %.3g (Eq.1 %.3g)  LIGGGHTS %.3g  "
                  "LAMMPS %.3g particle-steps/s  ratio %.2f (Eq.1 %.2f)  max punch force "
                  "%.4g / %.4g / %.4g N %s  peak RSS %.0f B/particle"
                  % (n, threads, steps, ours_rate, eq1, lig, lmp, ours_rate / top, eq1 / top,
                     f_ours, r["liggghts"]["upper_force_max_N"],
                     r["lammps"]["upper_force_max_N"], "agree" if agree else "DISAGREE",
                     1024.0 * r["tabletsim_linear"]["peak_rss_kb"] / n), flush=True)
        if measure_cores:
            # The round whose cores together ran fastest, against the team on all of them.
            cores = max(core_rounds, key=sum)
            team = max(thread_counts)
            share = rates[(team, "tabletsim_linear")] / sum(cores)
            row_of[team]["one_thread_per_core_particle_steps_per_s"] = cores
            row_of[team]["per_core_runs_particle_steps_per_s"] = core_rounds
            row_of[team]["team_share_of_cores"] = share
            if 1 in row_of:
                row_of[1]["one_thread_core_per_round"] = one_thread_cores
            where = ("; one-thread runs on core %s by round" % ",".join(map(str, one_thread_cores))
                     if 1 in thread_counts else "")
            print("N=%-7d one thread pinned to each of cores %s at once: %s particle-steps/s, "
                  "sum %.3g (fastest over slowest core %.2f); tabletsim on %d threads reaches "
                  "%.2f of the sum%s"
                  % (n, ",".join(map(str, team_cores)), " + ".join("%.3g" % c for c in cores),
                     sum(cores), max(cores) / min(cores), team, share, where), flush=True)
        # Each code's speed-up over its own rate on the first thread count, from the same rounds.
        for threads in thread_counts[1:]:
            base = thread_counts[0]
            speedup = {code: rates[(threads, code)] / rates[(base, code)] for code in codes}
            row_of[threads]["speedup_over_%d_threads" % base] = speedup
            print("N=%-7d %d threads over %d: tabletsim %.2fx (Eq.1 %.2fx)  LIGGGHTS %.2fx  "
                  "LAMMPS %.2fx" % (n, threads, base, speedup["tabletsim_linear"],
                                    speedup["tabletsim_eq1"], speedup["liggghts"],
                                    speedup["lammps"]), flush=True)
    with open(os.path.join(out, "compare.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print("results: %s/compare.json" % out)
    return 0 if all(r["forces_agree"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
