// engine/wall_kernel_body.inc — the loops of evaluateWallContacts, included once per instruction
// set (pair_kernels.cpp, pair_kernels_avx2.cpp, pair_kernels_avx512.cpp). The same IEEE
// operations, in the same order, as wallContact in engine.cpp (plane or cylinder geometry, then
// contactForce; the law's part in contact_lane.h), so every variant gives the same bits. Passes:
// geometry of every entry (vector lanes; plane and cylinder both computed, one selected), the
// touching entries moved to the front, exp(a·δ) and exp(a·δ_max) for them with std::exp's bits
// (exp(a·δ) in lanes through glibcExp in the AVX2 and AVX-512 variants where it matches libm,
// otherwise libm's exp in a plain loop as the scalar path calls it; none where the wall's law has
// A = 0), the contact law for the touching ones.
// Needs -fno-trapping-math (selects may evaluate both sides) and -ffp-contract=off.
int WALL_KERNEL_NAME(const WallKernelInput& in, WallKernelOutput& out, int begin, int end) {
    const int* __restrict particleOf = in.particle;
    const int* __restrict wallOf = in.wall;
    const WallLaneParams* __restrict walls = in.walls;
    const double* __restrict x = in.position;
    const double* __restrict v = in.velocity;
    const double* __restrict w = in.spin;
    const double* __restrict radius = in.radius;
    const double* __restrict history = in.history;
    double* __restrict status = out.status.data();
    int* __restrict touchingEntry = out.touchingEntry.data();
    double* __restrict nxOut = out.nx.data();
    double* __restrict nyOut = out.ny.data();
    double* __restrict nzOut = out.nz.data();
    double* __restrict overlapOut = out.overlap.data();
    double* __restrict expAt = out.expAt.data();
    double* __restrict expMax = out.expMax.data();
    double* __restrict fx = out.fx.data();
    double* __restrict fy = out.fy.data();
    double* __restrict fz = out.fz.data();
    double* __restrict ax = out.ax.data();
    double* __restrict ay = out.ay.data();
    double* __restrict az = out.az.data();
    double* __restrict normalOut = out.normal.data();
    double* __restrict stiffnessOut = out.stiffness.data();
    double* __restrict xi0Out = out.xi0.data();
    double* __restrict xi1Out = out.xi1.data();
    double* __restrict xi2Out = out.xi2.data();
    double* __restrict maxOverlapOut = out.maxOverlap.data();
    const double dt = in.dt;
    const int count = end - begin;
    // 1. Overlap and normal (n from the particle to the wall); status 0: the wall is disabled
    // (history kept), 1: apart (history reset), 2: touching. Entry e is stored at e − begin.
    for (const EntryRange range : wholeVectors(begin, end)) {
#pragma omp simd
        for (int e = range.from; e < range.to; ++e) {
            const int i = particleOf[e], wl = wallOf[e];
            const double x0 = x[3 * i], x1 = x[3 * i + 1], x2 = x[3 * i + 2];
            const double r = radius[i];
            const double rx = x0 - walls[wl].px, ry = x1 - walls[wl].py, rz = x2 - walls[wl].pz;
            // Plane: gap = (x − p)·n̂, δ = R − gap, normal −n̂.
            const double gap = (rx * walls[wl].nx + ry * walls[wl].ny) + rz * walls[wl].nz;
            const double planeOverlap = r - gap;
            // Cylinder (die wall): radial distance ρ, δ = R − (R_die − ρ), normal radial/ρ.
            const double rho2 = (rx * rx + ry * ry) + 0.0 * 0.0;
            const double inside = (walls[wl].radius - r) * (1.0 - 1e-9);
            const bool clear = (x2 < walls[wl].zMin) | (x2 > walls[wl].zMax) |
                               ((inside > 0.0) & (rho2 < inside * inside));
            const double rho = std::sqrt(rho2);
            const double cylinderOverlap = clear ? -1.0 : r - (walls[wl].radius - rho);
            const bool central = rho > 0.0;
            const bool plane = walls[wl].plane != 0.0;
            const double overlap = plane ? planeOverlap : cylinderOverlap;
            nxOut[e - begin] = plane ? -walls[wl].nx : (central ? rx / rho : 1.0);
            nyOut[e - begin] = plane ? -walls[wl].ny : (central ? ry / rho : 0.0);
            nzOut[e - begin] = plane ? -walls[wl].nz : (central ? 0.0 / rho : 0.0);
            overlapOut[e - begin] = overlap;
            status[e - begin] = walls[wl].enabled == 0.0 ? 0.0 : (overlap <= 0.0 ? 1.0 : 2.0);
        }
    }
    // The touching entries moved to the front, in order: the next passes work on them alone.
    int touching = 0;
    for (int k = 0; k < count; ++k) {
        touchingEntry[touching] = begin + k;
        nxOut[touching] = nxOut[k];
        nyOut[touching] = nyOut[k];
        nzOut[touching] = nzOut[k];
        overlapOut[touching] = overlapOut[k];
        touching += status[k] == 2.0;
    }
    // 2. exp(a·δ) and exp(a·δ_max) (exponentialTerm) with the wall's law, exp(a·δ_max) through
    // the memo; exp(a·δ) in vector lanes through glibcExp where it gives std::exp's bits (as in
    // the contact kernel).
    bool expInLanes = false;
#ifdef WALL_KERNEL_GLIBC_EXP
    if (vectorExpMatchesLibm()) {
        double beyond = 0.0;
        for (const EntryRange range : wholeVectors(0, touching)) {
#pragma omp simd reduction(max : beyond)
            for (int t = range.from; t < range.to; ++t) {
                const WallLaneParams& wall = walls[wallOf[touchingEntry[t]]];
                const double argument = wall.a * overlapOut[t];
                expAt[t] = wall.A != 0.0 ? glibcExp(argument) : 1.0;
                beyond = (wall.A == 0.0) | glibcExpCovers(argument) ? beyond : 1.0;
            }
        }
        expInLanes = beyond == 0.0;
    }
#endif
    for (int t = 0; t < touching; ++t) {
        const int e = touchingEntry[t];
        const WallLaneParams& wall = walls[wallOf[e]];
        const double overlap = overlapOut[t], maxOverlap = history[4 * e + 3];
        if (!expInLanes) expAt[t] = wall.A != 0.0 ? std::exp(wall.a * overlap) : 1.0;
        expMax[t] = wall.A == 0.0           ? 1.0
                    : overlap >= maxOverlap ? expAt[t]
                                            : memoizedExp(wall.a * maxOverlap, in.expMemo, e);
    }
    // 3. Plastic normal force and friction (contact_lane.h); the wall has infinite mass.
    for (const EntryRange range : wholeVectors(0, touching)) {
#pragma omp simd
        for (int t = range.from; t < range.to; ++t) {
            const int e = touchingEntry[t];
            const int i = particleOf[e], wl = wallOf[e];
            const double nx = nxOut[t], ny = nyOut[t], nz = nzOut[t];
            const double r = radius[i];
            const double w0 = w[3 * i], w1 = w[3 * i + 1], w2 = w[3 * i + 2];
            // v_rel = v − v_wall + R·(ω × n)
            const double vx = (v[3 * i] - walls[wl].vx) + r * (w1 * nz - w2 * ny);
            const double vy = (v[3 * i + 1] - walls[wl].vy) + r * (w2 * nx - w0 * nz);
            const double vz = (v[3 * i + 2] - walls[wl].vz) + r * (w0 * ny - w1 * nx);
            const LaneLaw law{walls[wl].k, walls[wl].a, walls[wl].A, walls[wl].B, walls[wl].mu};
            const ContactLane lane = plasticContactLane(
                law, overlapOut[t], nx, ny, nz, vx, vy, vz, history[4 * e], history[4 * e + 1],
                history[4 * e + 2], history[4 * e + 3], expAt[t], expMax[t], dt);
            fx[t] = lane.fx;
            fy[t] = lane.fy;
            fz[t] = lane.fz;
            ax[t] = lane.ax;
            ay[t] = lane.ay;
            az[t] = lane.az;
            normalOut[t] = lane.normal;
            stiffnessOut[t] = lane.stiffness;
            xi0Out[t] = lane.xi0;
            xi1Out[t] = lane.xi1;
            xi2Out[t] = lane.xi2;
            maxOverlapOut[t] = lane.maxOverlap;
        }
    }
    return touching;
}
