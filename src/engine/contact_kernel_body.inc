// engine/contact_kernel_body.inc — the loops of evaluateContactPairs, included once per
// instruction set (pair_kernels.cpp, pair_kernels_avx2.cpp, pair_kernels_avx512.cpp). The same
// IEEE operations, in the same order, as the scalar path does for one unbonded pair (the pair loop
// in engine.cpp with contactForce, plasticNormalForce of contact_law.h and tangentialForce of
// friction.h), so every variant gives the same bits. Passes: the distance (vector lanes), the
// touching pairs picked out, Eq. 1's exponentials with libm's exp as the scalar path calls it (a
// plain loop; none for a linear law, A = 0), everything else for the touching pairs (vector
// lanes, branch-free: each condition is a select).
// Needs -fno-trapping-math (selects may evaluate both sides) and -ffp-contract=off.
int CONTACT_KERNEL_NAME(const ContactKernelInput& in, ContactKernelOutput& out, int count) {
    const int* __restrict pairOf = in.pair;
    const int* __restrict first = in.first;
    const int* __restrict second = in.second;
    const double* __restrict x = in.position;
    const double* __restrict v = in.velocity;
    const double* __restrict w = in.spin;
    const double* __restrict radius = in.radius;
    const double* __restrict mass = in.mass;
    const double* __restrict history = in.history;
    double* __restrict fx = out.fx.data();
    double* __restrict fy = out.fy.data();
    double* __restrict fz = out.fz.data();
    double* __restrict ax = out.ax.data();
    double* __restrict ay = out.ay.data();
    double* __restrict az = out.az.data();
    double* __restrict stiffnessOut = out.stiffness.data();
    double* __restrict mEffOut = out.mEff.data();
    double* __restrict loadingForceOut = out.loadingForce.data();
    double* __restrict distOut = out.dist.data();
    double* __restrict sepX = out.sepX.data();
    double* __restrict sepY = out.sepY.data();
    double* __restrict sepZ = out.sepZ.data();
    double* __restrict touchingOut = out.touching.data();
    int* __restrict touchingPair = out.touchingPair.data();
    double* __restrict xi0Out = out.xi0.data();
    double* __restrict xi1Out = out.xi1.data();
    double* __restrict xi2Out = out.xi2.data();
    double* __restrict maxOverlapOut = out.maxOverlap.data();
    double* __restrict expAt = out.expAt.data();
    double* __restrict expMax = out.expMax.data();
    const double k = in.k, a = in.a, A = in.A, B = in.B, mu = in.friction, dt = in.dt;
    // 1. Centre distance; a pair touches while 0 < |d| < S (coincident centres have no normal).
#pragma omp simd
    for (int e = 0; e < count; ++e) {
        const int c = pairOf[e];
        const int i = first[c], j = second[c];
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
    // The touching pairs moved to the front, in order: the next passes work on them alone.
    int touching = 0;
    for (int e = 0; e < count; ++e) {
        touchingPair[touching] = pairOf[e];
        sepX[touching] = sepX[e];
        sepY[touching] = sepY[e];
        sepZ[touching] = sepZ[e];
        distOut[touching] = distOut[e];
        touching += touchingOut[e] != 0.0;
    }
    // 2. exp(a·δ) and exp(a·δ_max) (exponentialTerm): only where the pair touches, only for Eq. 1.
    if (A != 0.0) {
        for (int e = 0; e < touching; ++e) {
            const int c = touchingPair[e];
            const double overlap = (radius[first[c]] + radius[second[c]]) - distOut[e];
            const double maxOverlap = history[4 * c + 3];
            expAt[e] = std::exp(a * overlap);
            expMax[e] = overlap >= maxOverlap ? expAt[e] : std::exp(a * maxOverlap);
        }
    } else {
        for (int e = 0; e < touching; ++e) expAt[e] = expMax[e] = 1.0;
    }
    // 3. Plastic normal force (Eq. 1 loading, the unloading line), friction, results.
#pragma omp simd
    for (int e = 0; e < touching; ++e) {
        const int c = touchingPair[e];
        const int i = first[c], j = second[c];
        const double dx = sepX[e], dy = sepY[e], dz = sepZ[e];
        const double ri = radius[i], rj = radius[j];
        const double r = distOut[e];
        const double nx = dx / r, ny = dy / r, nz = dz / r;
        const double sx = ri * w[3 * i] + rj * w[3 * j], sy = ri * w[3 * i + 1] + rj * w[3 * j + 1],
                     sz = ri * w[3 * i + 2] + rj * w[3 * j + 2];
        const double vx = (v[3 * i] - v[3 * j]) + (sy * nz - sz * ny);
        const double vy = (v[3 * i + 1] - v[3 * j + 1]) + (sz * nx - sx * nz);
        const double vz = (v[3 * i + 2] - v[3 * j + 2]) + (sx * ny - sy * nx);
        const double mi = mass[i], mj = mass[j];
        const double mEff = mi * mj / (mi + mj);
        const double overlap = (ri + rj) - r;
        const double overlapRate = (vx * nx + vy * ny) + vz * nz;  // > 0 while approaching
        // plasticNormalForce: load along f while δ ≥ δ_max, else the line from (δ_max, f(δ_max)).
        const double h3 = history[4 * c + 3];
        const bool loading = overlap >= h3;
        const double ex = expAt[e];
        const double peak = loading ? overlap : h3;  // δ_max after this step
        const double exPeak = loading ? ex : expMax[e];
        const double f = k * overlap + A * (ex - 1.0);
        const double loadingStiffness = k + A * a * ex;
        const double fPeak = k * peak + A * (exPeak - 1.0);
        // workGivenExp(δ_max, e_max): W = k·δ²/2 + A·((e − 1)/a − δ), by its series for small a·δ.
        const double xPeak = a * peak;
        const double expPart = xPeak < 1e-3
                                   ? peak * xPeak * (0.5 + xPeak * (1.0 / 6.0 + xPeak / 24.0))
                                   : (exPeak - 1.0) / a - peak;
        const double work = 0.5 * k * peak * peak + A * expPart;
        const double unloadSlope = fPeak * fPeak / (2.0 * B * work);
        const double line = fPeak - unloadSlope * (peak - overlap);
        const double normal = loading ? f : (0.0 < line ? line : 0.0);
        const double peakStiffness = k + A * a * exPeak;
        const double stiffness = peakStiffness < unloadSlope ? unloadSlope : peakStiffness;
        // tangentialForce (friction.h) with v_t = v_rel − (v_rel·n)·n and k_t = (2/7)·f'(δ).
        const double h0 = history[4 * c], h1 = history[4 * c + 1], h2 = history[4 * c + 2];
        const double oldLength2 = (h0 * h0 + h1 * h1) + h2 * h2;
        const double hn = (h0 * nx + h1 * ny) + h2 * nz;
        double t0 = h0 - hn * nx, t1 = h1 - hn * ny, t2 = h2 - hn * nz;
        const double newLength2 = (t0 * t0 + t1 * t1) + t2 * t2;
        const double keepLength = std::sqrt(oldLength2 / newLength2);
        const bool rotated = oldLength2 > 0.0;
        const bool rescaled = rotated & (newLength2 > 0.0);
        t0 = rescaled ? t0 * keepLength : (rotated ? t0 : h0);
        t1 = rescaled ? t1 * keepLength : (rotated ? t1 : h1);
        t2 = rescaled ? t2 * keepLength : (rotated ? t2 : h2);
        t0 = t0 + (vx - overlapRate * nx) * dt;
        t1 = t1 + (vy - overlapRate * ny) * dt;
        t2 = t2 + (vz - overlapRate * nz) * dt;
        const double kt = 2.0 / 7.0 * loadingStiffness;
        double g0 = -kt * t0, g1 = -kt * t1, g2 = -kt * t2;
        const double cap = mu * std::abs(normal);
        const double ftLength2 = (g0 * g0 + g1 * g1) + g2 * g2;
        const bool slips = ftLength2 > cap * cap;
        const double toCap = cap / std::sqrt(ftLength2);
        g0 = slips ? g0 * toCap : g0;
        g1 = slips ? g1 * toCap : g1;
        g2 = slips ? g2 * toCap : g2;
        const bool springy = kt > 0.0;
        t0 = slips ? (springy ? -g0 / kt : 0.0) : t0;
        t1 = slips ? (springy ? -g1 / kt : 0.0) : t1;
        t2 = slips ? (springy ? -g2 / kt : 0.0) : t2;
        xi0Out[e] = t0;
        xi1Out[e] = t1;
        xi2Out[e] = t2;
        maxOverlapOut[e] = peak;
        fx[e] = -normal * nx + g0;
        fy[e] = -normal * ny + g1;
        fz[e] = -normal * nz + g2;
        ax[e] = ny * g2 - nz * g1;
        ay[e] = nz * g0 - nx * g2;
        az[e] = nx * g1 - ny * g0;
        stiffnessOut[e] = stiffness;
        mEffOut[e] = mEff;
        loadingForceOut[e] = f;
    }
    return touching;
}
