// engine/kernels/contact_pairs.inc — the contact kernel (KernelTable::contactPairs), included by
// variant.inc once per instruction set. The geometry as the scalar pairContact computes it and the
// collision through the same plasticNormalLane and collisionLane (engine/contact.h, model/), so
// every variant gives the scalar path's bits. Passes: the pairs' particles copied, the distance
// (vector lanes), the touching pairs picked out with their histories, Eq. 1's exponentials with
// std::exp's bits (with TABLETSIM_KERNEL_VECTOR_EXP in lanes through glibcExp where it matches
// libm, otherwise a plain loop calling std::exp as the scalar path does; none for a linear law,
// A = 0), the collision for the touching pairs (vector lanes, branch-free).

/// Each entry's particles i and j, copied by plain loads: the pair arrays are read in ascending
/// order, which the processor's prefetcher follows (it does not follow gathers). With
/// in.prefetchAhead: the cache lines that the pair that many places on will gather (its partner's
/// position, velocity, spin, radius and mass) and, from half as far on, its history, asked for
/// now; the partners' lines are the gathers that stall in a bed beyond the L3.
void copyPairParticles(const ContactKernelInput& in, ContactKernelOutput& out, int count) {
    const int* __restrict pairOf = in.pair;
    const int* __restrict first = in.arrays.first;
    const int* __restrict second = in.arrays.second;
    int* __restrict iOf = out.firstOf.data();
    int* __restrict jOf = out.secondOf.data();
    for (int e = 0; e < count; ++e) {
        const int c = pairOf[e];
        iOf[e] = first[c];
        jOf[e] = second[c];
    }
    if (in.prefetchAhead <= 0) return;
    const char* historyBytes = reinterpret_cast<const char*>(in.arrays.history);
    for (int e = 0; e < count; ++e) {
        const int c = pairOf[e] + in.prefetchAhead;
        if (c >= in.arrays.pairs) continue;
        const int j = second[c];
        __builtin_prefetch(in.arrays.position + 3 * j);
        __builtin_prefetch(in.arrays.velocity + 3 * j);
        __builtin_prefetch(in.arrays.spin + 3 * j);
        __builtin_prefetch(in.arrays.radius + j);
        __builtin_prefetch(in.arrays.mass + j);
        __builtin_prefetch(historyBytes + 32 * static_cast<std::size_t>(c - in.prefetchAhead / 2));
    }
}

/// The centre distance of every entry, and whether it touches: 0 < |d| < S (coincident centres
/// have no normal).
void measurePairs(const ContactKernelInput& in, ContactKernelOutput& out, int count) {
    const double* __restrict x = in.arrays.position;
    const double* __restrict radius = in.arrays.radius;
    const int* __restrict iOf = out.firstOf.data();
    const int* __restrict jOf = out.secondOf.data();
    double* __restrict touchingOut = out.touching.data();
    double* __restrict sepX = out.sepX.data();
    double* __restrict sepY = out.sepY.data();
    double* __restrict sepZ = out.sepZ.data();
    double* __restrict distOut = out.dist.data();
    for (const EntryRange range : wholeVectors(0, count)) {
#pragma omp simd
        for (int e = range.from; e < range.to; ++e) {
            const int i = iOf[e], j = jOf[e];
            const double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1],
                         dz = x[3 * j + 2] - x[3 * i + 2];
            const double sumR = radius[i] + radius[j];
            const double dist2 = (dx * dx + dy * dy) + dz * dz;
            touchingOut[e] = (dist2 < sumR * sumR) & (dist2 != 0.0) ? 1.0 : 0.0;
            sepX[e] = dx;
            sepY[e] = dy;
            sepZ[e] = dz;
            distOut[e] = std::sqrt(dist2);
        }
    }
}

/// The touching pairs moved to the front, in order, with their histories (read in ascending order
/// as above): the next passes work on them alone, without gathers of the pair arrays. Returns how
/// many touch.
int gatherTouchingPairs(const ContactKernelInput& in, ContactKernelOutput& out, int count) {
    const int* __restrict pairOf = in.pair;
    const double* __restrict history = in.arrays.history;
    const double* __restrict touchingOut = out.touching.data();
    int* __restrict touchingPair = out.touchingPair.data();
    int* __restrict iOf = out.firstOf.data();
    int* __restrict jOf = out.secondOf.data();
    double* __restrict h0 = out.oldXi0.data();
    double* __restrict h1 = out.oldXi1.data();
    double* __restrict h2 = out.oldXi2.data();
    double* __restrict h3 = out.oldMaxOverlap.data();
    double* __restrict sepX = out.sepX.data();
    double* __restrict sepY = out.sepY.data();
    double* __restrict sepZ = out.sepZ.data();
    double* __restrict distOut = out.dist.data();
    int touching = 0;
    for (int e = 0; e < count; ++e) {
        const int c = pairOf[e];
        touchingPair[touching] = c;
        iOf[touching] = iOf[e];
        jOf[touching] = jOf[e];
        h0[touching] = history[4 * c];
        h1[touching] = history[4 * c + 1];
        h2[touching] = history[4 * c + 2];
        h3[touching] = history[4 * c + 3];
        sepX[touching] = sepX[e];
        sepY[touching] = sepY[e];
        sepZ[touching] = sepZ[e];
        distOut[touching] = distOut[e];
        touching += touchingOut[e] != 0.0;
    }
    return touching;
}

/// exp(a·δ) and exp(a·δ_max) (exponentialTerm) of the touching pairs, only for Eq. 1.
void pairExponentials(const ContactKernelInput& in, ContactKernelOutput& out, int touching) {
    const double* __restrict radius = in.arrays.radius;
    const int* __restrict iOf = out.firstOf.data();
    const int* __restrict jOf = out.secondOf.data();
    const double* __restrict h3 = out.oldMaxOverlap.data();
    const double* __restrict distOut = out.dist.data();
    double* __restrict expAt = out.expAt.data();
    double* __restrict expMax = out.expMax.data();
    const double a = in.law.a;
    if (in.law.A == 0.0) {
        for (int e = 0; e < touching; ++e) expAt[e] = expMax[e] = 1.0;
        return;
    }
#ifdef TABLETSIM_KERNEL_VECTOR_EXP
    // glibcExp in vector lanes where it gives std::exp's bits (vectorExpMatchesLibm), unless an
    // argument lies beyond its main path (never in a die: that is a·δ ≥ 512).
    if (vectorExpMatchesLibm()) {
        double beyond = 0.0;
        for (const EntryRange range : wholeVectors(0, touching)) {
#pragma omp simd reduction(max : beyond)
            for (int e = range.from; e < range.to; ++e) {
                const double overlap = (radius[iOf[e]] + radius[jOf[e]]) - distOut[e];
                const double maxOverlap = h3[e];
                const double ex = glibcExp(a * overlap);
                expAt[e] = ex;
                expMax[e] = overlap >= maxOverlap ? ex : glibcExp(a * maxOverlap);
                const bool covered = glibcExpCovers(a * overlap) & glibcExpCovers(a * maxOverlap);
                beyond = covered ? beyond : 1.0;
            }
        }
        if (beyond == 0.0) return;
    }
#endif
    for (int e = 0; e < touching; ++e) {
        const double overlap = (radius[iOf[e]] + radius[jOf[e]]) - distOut[e];
        const double maxOverlap = h3[e];
        expAt[e] = std::exp(a * overlap);
        expMax[e] = overlap >= maxOverlap ? expAt[e] : std::exp(a * maxOverlap);
    }
}

/// Plastic normal force (Eq. 1 loading, the unloading line) and friction of the touching pairs;
/// returns their least m_eff/k_eff of the step limit (time_step.h, massPerStiffness).
double collidePairs(const ContactKernelInput& in, ContactKernelOutput& out, int touching) {
    const double* __restrict v = in.arrays.velocity;
    const double* __restrict w = in.arrays.spin;
    const double* __restrict radius = in.arrays.radius;
    const double* __restrict mass = in.arrays.mass;
    const int* __restrict iOf = out.firstOf.data();
    const int* __restrict jOf = out.secondOf.data();
    const double* __restrict sepX = out.sepX.data();
    const double* __restrict sepY = out.sepY.data();
    const double* __restrict sepZ = out.sepZ.data();
    const double* __restrict distOut = out.dist.data();
    const double* __restrict h0 = out.oldXi0.data();
    const double* __restrict h1 = out.oldXi1.data();
    const double* __restrict h2 = out.oldXi2.data();
    const double* __restrict h3 = out.oldMaxOverlap.data();
    const double* __restrict expAt = out.expAt.data();
    const double* __restrict expMax = out.expMax.data();
    double* __restrict fx = out.fx.data();
    double* __restrict fy = out.fy.data();
    double* __restrict fz = out.fz.data();
    double* __restrict ax = out.ax.data();
    double* __restrict ay = out.ay.data();
    double* __restrict az = out.az.data();
    double* __restrict stiffnessOut = out.stiffness.data();
    double* __restrict mEffOut = out.mEff.data();
    double* __restrict loadingForceOut = out.loadingForce.data();
    double* __restrict xi0Out = out.xi0.data();
    double* __restrict xi1Out = out.xi1.data();
    double* __restrict xi2Out = out.xi2.data();
    double* __restrict maxOverlapOut = out.maxOverlap.data();
    const ContactLaw law = in.law;
    const double mu = in.friction, dt = in.dt;
    double minMassPerStiffness = std::numeric_limits<double>::infinity();
    for (const EntryRange range : wholeVectors(0, touching)) {
#pragma omp simd reduction(min : minMassPerStiffness)
        for (int e = range.from; e < range.to; ++e) {
            const int i = iOf[e], j = jOf[e];
            const double ri = radius[i], rj = radius[j];
            const double r = distOut[e];
            const double nx = sepX[e] / r, ny = sepY[e] / r, nz = sepZ[e] / r;
            const Lane3 vRel = pairContactVelocity(v, w, i, j, ri, rj, nx, ny, nz);
            const double mi = mass[i], mj = mass[j];
            const double mEff = mi * mj / (mi + mj);
            const NormalForce normal =
                plasticNormalLane(law, (ri + rj) - r, h3[e], expAt[e], expMax[e]);
            const Collision lane = collisionLane(normal, mu, nx, ny, nz, vRel.x, vRel.y, vRel.z,
                                                 h0[e], h1[e], h2[e], dt);
            xi0Out[e] = lane.xi0;
            xi1Out[e] = lane.xi1;
            xi2Out[e] = lane.xi2;
            maxOverlapOut[e] = lane.maxOverlap;
            fx[e] = lane.fx;
            fy[e] = lane.fy;
            fz[e] = lane.fz;
            ax[e] = lane.ax;
            ay[e] = lane.ay;
            az[e] = lane.az;
            stiffnessOut[e] = lane.stiffness;
            mEffOut[e] = mEff;
            loadingForceOut[e] = lane.loadingForce;
            const double q = lane.stiffness > 0.0 ? mEff / lane.stiffness
                                                  : std::numeric_limits<double>::infinity();
            minMassPerStiffness = q < minMassPerStiffness ? q : minMassPerStiffness;
        }
    }
    return minMassPerStiffness;
}

int contactPairs(const ContactKernelInput& in, ContactKernelOutput& out, int count) {
    copyPairParticles(in, out, count);
    measurePairs(in, out, count);
    const int touching = gatherTouchingPairs(in, out, count);
    pairExponentials(in, out, touching);
    out.minMassPerStiffness = collidePairs(in, out, touching);
    return touching;
}
