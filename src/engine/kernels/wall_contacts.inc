// engine/kernels/wall_contacts.inc — the wall kernel (KernelTable::wallContacts), included by
// variant.inc once per instruction set: the geometry through the scalar wallContact's
// wallOverlapLane (plane and cylinder both computed, one selected) and the collision through its
// plasticNormalLane and collisionLane (engine/contact.h), so every variant gives the scalar path's
// bits. Passes: geometry of every entry (vector lanes), the touching entries moved to the front,
// exp(a·δ) and exp(a·δ_max) for them with std::exp's bits (exp(a·δ) with
// TABLETSIM_KERNEL_VECTOR_EXP in lanes through glibcExp where it matches libm, otherwise libm's exp
// in a plain loop as the scalar path calls it; none where the wall's law has A = 0), the collision
// for the touching ones.
/// Overlap and normal of entries [begin, end) (n from the particle to the wall), stored at
/// e − begin; status 0: the wall is disabled (history kept), 1: apart (history reset), 2: touching.
void measureWallEntries(const WallKernelInput& in, WallKernelOutput& out, int begin, int end) {
    const int* __restrict particleOf = in.particle;
    const int* __restrict wallOf = in.wall;
    const WallLaneParams* __restrict walls = in.walls;
    const double* __restrict x = in.position;
    const double* __restrict radius = in.radius;
    double* __restrict status = out.status.data();
    double* __restrict nxOut = out.nx.data();
    double* __restrict nyOut = out.ny.data();
    double* __restrict nzOut = out.nz.data();
    double* __restrict overlapOut = out.overlap.data();
    for (const EntryRange range : wholeVectors(begin, end)) {
#pragma omp simd
        for (int e = range.from; e < range.to; ++e) {
            const int i = particleOf[e], wl = wallOf[e];
            const WallOverlap g = wallOverlapLane(
                walls[wl].plane != 0.0, walls[wl].px, walls[wl].py, walls[wl].pz, walls[wl].nx,
                walls[wl].ny, walls[wl].nz, walls[wl].radius, walls[wl].zMin, walls[wl].zMax,
                x[3 * i], x[3 * i + 1], x[3 * i + 2], radius[i]);
            nxOut[e - begin] = g.nx;
            nyOut[e - begin] = g.ny;
            nzOut[e - begin] = g.nz;
            overlapOut[e - begin] = g.overlap;
            status[e - begin] = walls[wl].enabled == 0.0 ? 0.0 : (g.overlap <= 0.0 ? 1.0 : 2.0);
        }
    }
}

/// The touching entries moved to the front, in order: the next passes work on them alone.
/// Returns how many touch.
int gatherTouchingEntries(WallKernelOutput& out, int begin, int count) {
    const double* __restrict status = out.status.data();
    int* __restrict touchingEntry = out.touchingEntry.data();
    double* __restrict nxOut = out.nx.data();
    double* __restrict nyOut = out.ny.data();
    double* __restrict nzOut = out.nz.data();
    double* __restrict overlapOut = out.overlap.data();
    int touching = 0;
    for (int k = 0; k < count; ++k) {
        touchingEntry[touching] = begin + k;
        nxOut[touching] = nxOut[k];
        nyOut[touching] = nyOut[k];
        nzOut[touching] = nzOut[k];
        overlapOut[touching] = overlapOut[k];
        touching += status[k] == 2.0;
    }
    return touching;
}

/// exp(a·δ) and exp(a·δ_max) (exponentialTerm) of the touching entries with their wall's law,
/// exp(a·δ_max) through the memo; exp(a·δ) in vector lanes through glibcExp where it gives
/// std::exp's bits (as in the contact kernel).
void wallExponentials(const WallKernelInput& in, WallKernelOutput& out, int touching) {
    const int* __restrict wallOf = in.wall;
    const WallLaneParams* __restrict walls = in.walls;
    const double* __restrict history = in.history;
    const int* __restrict touchingEntry = out.touchingEntry.data();
    const double* __restrict overlapOut = out.overlap.data();
    double* __restrict expAt = out.expAt.data();
    double* __restrict expMax = out.expMax.data();
    bool expInLanes = false;
#ifdef TABLETSIM_KERNEL_VECTOR_EXP
    if (vectorExpMatchesLibm()) {
        double beyond = 0.0;
        for (const EntryRange range : wholeVectors(0, touching)) {
#pragma omp simd reduction(max : beyond)
            for (int t = range.from; t < range.to; ++t) {
                const WallLaneParams& wall = walls[wallOf[touchingEntry[t]]];
                const double argument = wall.law.a * overlapOut[t];
                expAt[t] = wall.law.A != 0.0 ? glibcExp(argument) : 1.0;
                beyond = (wall.law.A == 0.0) | glibcExpCovers(argument) ? beyond : 1.0;
            }
        }
        expInLanes = beyond == 0.0;
    }
#endif
    for (int t = 0; t < touching; ++t) {
        const int e = touchingEntry[t];
        const WallLaneParams& wall = walls[wallOf[e]];
        const double overlap = overlapOut[t], maxOverlap = history[4 * e + 3];
        if (!expInLanes) expAt[t] = wall.law.A != 0.0 ? std::exp(wall.law.a * overlap) : 1.0;
        expMax[t] = wall.law.A == 0.0       ? 1.0
                    : overlap >= maxOverlap ? expAt[t]
                                            : memoizedExp(wall.law.a * maxOverlap, in.expMemo, e);
    }
}

/// Plastic normal force and friction of the touching entries; the wall has infinite mass.
void collideWithWalls(const WallKernelInput& in, WallKernelOutput& out, int touching) {
    const int* __restrict particleOf = in.particle;
    const int* __restrict wallOf = in.wall;
    const WallLaneParams* __restrict walls = in.walls;
    const double* __restrict v = in.velocity;
    const double* __restrict w = in.spin;
    const double* __restrict radius = in.radius;
    const double* __restrict history = in.history;
    const int* __restrict touchingEntry = out.touchingEntry.data();
    const double* __restrict nxOut = out.nx.data();
    const double* __restrict nyOut = out.ny.data();
    const double* __restrict nzOut = out.nz.data();
    const double* __restrict overlapOut = out.overlap.data();
    const double* __restrict expAt = out.expAt.data();
    const double* __restrict expMax = out.expMax.data();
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
    for (const EntryRange range : wholeVectors(0, touching)) {
#pragma omp simd
        for (int t = range.from; t < range.to; ++t) {
            const int e = touchingEntry[t];
            const int i = particleOf[e], wl = wallOf[e];
            const double nx = nxOut[t], ny = nyOut[t], nz = nzOut[t];
            const Lane3 vRel = wallContactVelocity(v, w, i, radius[i], walls[wl].vx, walls[wl].vy,
                                                   walls[wl].vz, nx, ny, nz);
            const ContactLaw law{walls[wl].law.k, walls[wl].law.a, walls[wl].law.A,
                                 walls[wl].law.B};
            const NormalForce normal =
                plasticNormalLane(law, overlapOut[t], history[4 * e + 3], expAt[t], expMax[t]);
            const Collision lane =
                collisionLane(normal, walls[wl].mu, nx, ny, nz, vRel.x, vRel.y, vRel.z,
                              history[4 * e], history[4 * e + 1], history[4 * e + 2], dt);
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
}

int wallContacts(const WallKernelInput& in, WallKernelOutput& out, int begin, int end) {
    measureWallEntries(in, out, begin, end);
    const int touching = gatherTouchingEntries(out, begin, end - begin);
    wallExponentials(in, out, touching);
    collideWithWalls(in, out, touching);
    return touching;
}
