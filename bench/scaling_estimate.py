#!/usr/bin/env python3
"""bench/scaling_estimate.py — the estimates of docs/scaling.md: one real-size tablet split into
columns over MPI ranks, from the engine's measured costs and neighbour statistics.

    bench/scaling_estimate.py --ns-per-particle-step 128 --pairs-per-pellet 5.29 \
        --bytes-per-pellet 777 --bonded-factor 1.41 --bonds-per-pellet 3.99

Prints as Markdown, for MCC-like pellets of 100 µm and 50 µm in the paper's 9 mm die pressed to
3.2 mm: the pellet count, pairs and bonds, the steps of one cycle, the time on one core, and per
rank count P the pellets and ghosts per rank, the bytes sent per step, the share of duplicated
pair work, the memory per rank and the parallel efficiency in a node (shared memory) and over a
network, with the cycle's wall time over the network.
"""
import argparse
import math

DIE_DIAMETER = 9.0e-3  # m
PRESSED_HEIGHT = 3.2e-3  # m, at maximum compression
SOLID_FRACTION = 0.80  # at maximum compression (the paper's tablet reaches 0.86 relative density)
PAPER_D_MEAN = 0.855e-3  # m
PAPER_STEPS = 1.1e6  # compaction steps of the paper's tablet (summary.json: compression_steps)
D_MAX_OVER_MEAN = 1.0 / 0.855  # the paper's size range 0.71–1.00 mm, scaled
SKIN_OVER_MEAN = 0.117  # the automatic skin of the paper's tablet (0.1 mm) over d_mean
GHOST_BYTES = 72  # position, velocity, spin: 9 doubles per ghost per step
BOND_BYTES = 69  # a bond in the bond store (docs/performance.md, "Memory")
PAIR_FRACTION_OF_STEP = 0.7  # share of a step's cost in the pair pass (duplicated across ranks)

NETWORKS = {  # latency α [s], bandwidth β [B/s]
    "node (shared memory)": (0.5e-6, 10e9),
    "network (100 Gb/s InfiniBand)": (2.0e-6, 10e9),
}


def estimate(d_mean, ranks, ns_per_step, bonded_factor):
    area = math.pi * DIE_DIAMETER ** 2 / 4
    volume = area * PRESSED_HEIGHT
    pellet_volume = math.pi / 6 * d_mean ** 3
    n = SOLID_FRACTION * volume / pellet_volume
    steps = PAPER_STEPS * PAPER_D_MEAN / d_mean  # Δt ∝ sqrt(m/k) ∝ d when k scales with d
    cost = ns_per_step * 1e-9 * bonded_factor  # s per particle-step, bonded tablet
    one_core = n * steps * cost
    rows = []
    for p in ranks:
        side = math.sqrt(area / p)  # square columns along the punch axis
        halo = d_mean * (D_MAX_OVER_MEAN + SKIN_OVER_MEAN)
        owned = n / p
        ghosts = min(owned, owned * 4 * halo / side) if p > 1 else 0.0
        duplicated = ghosts / owned * PAIR_FRACTION_OF_STEP / 2 if p > 1 else 0.0
        compute = owned * cost * (1 + duplicated)
        effs = []
        for alpha, beta in NETWORKS.values():
            if p == 1:
                effs.append(1.0)
                continue
            neighbours = min(8, p - 1)
            comm = ghosts * GHOST_BYTES / beta + neighbours * alpha + 2 * alpha * math.log2(p)
            effs.append(owned * cost / (compute + comm))
        rows.append((p, owned, ghosts, ghosts * GHOST_BYTES, duplicated, compute, effs))
    return n, steps, one_core, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ns-per-particle-step", type=float, required=True,
                    help="the engine's bare cost at 10^5–10^6 pellets, one thread (bench_engine)")
    ap.add_argument("--pairs-per-pellet", type=float, required=True,
                    help="listed pairs per pellet at that size (bench_engine)")
    ap.add_argument("--bytes-per-pellet", type=float, required=True,
                    help="peak RSS per pellet at that size, bonds excluded (bench_engine)")
    ap.add_argument("--bonded-factor", type=float, required=True,
                    help="a bonded tablet's step over a bare bed's of the same pellets")
    ap.add_argument("--bonds-per-pellet", type=float, required=True,
                    help="bonds per pellet of the pressed tablet (summary.json: bonds_final / n)")
    ap.add_argument("--ranks", default="1,16,64,256,1024")
    a = ap.parse_args()
    ranks = [int(r) for r in a.ranks.split(",")]
    per_pellet = a.bytes_per_pellet + a.bonds_per_pellet * BOND_BYTES
    print("| pellet d | pellets | listed pairs | bonds | steps per cycle | one core | memory |")
    print("|---|---|---|---|---|---|---|")
    for d in (100e-6, 50e-6):
        n, steps, one_core, _ = estimate(d, [1], a.ns_per_particle_step, a.bonded_factor)
        print(f"| {d * 1e6:.0f} µm | {n:.2g} | {a.pairs_per_pellet * n:.2g} | "
              f"{a.bonds_per_pellet * n:.2g} | {steps:.2g} | {one_core / 3600:,.0f} h | "
              f"{n * per_pellet / 1e9:.1f} GB |")
    for d in (100e-6, 50e-6):
        n, steps, one_core, rows = estimate(d, ranks, a.ns_per_particle_step, a.bonded_factor)
        print(f"\n{d * 1e6:.0f} µm ({n:.2g} pellets):\n")
        print("| ranks | pellets / rank | ghosts / rank | sent / step | duplicated | step | "
              "memory / rank | efficiency in a node | over a network | cycle |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for p, owned, ghosts, sent, dup, compute, effs in rows:
            cycle = one_core / p / effs[1]
            print(f"| {p} | {owned:.2g} | {ghosts:.2g} | {sent / 1e6:.2f} MB | {100 * dup:.0f} % | "
                  f"{compute * 1e3:.2f} ms | {(owned + ghosts) * per_pellet / 1e6:.0f} MB | "
                  f"{effs[0]:.2f} | {effs[1]:.2f} | {cycle / 3600:,.1f} h |")


if __name__ == "__main__":
    main()
