// engine/bonded_kernel_body.inc — the loop of evaluateBondedPairs, included once per instruction
// set (pair_kernels.cpp, pair_kernels_avx2.cpp, pair_kernels_avx512.cpp). Branch-free: every
// condition is a select, so the compiler can run the loop in vector lanes. Each lane performs the
// same IEEE operations, in the same order, as the scalar path does for one pair (bondedPairForce
// in engine.cpp with bond_law.h and friction.h, then bondReforms, and the step limit's
// massPerStiffness), so every variant gives the same bits. Needs -fno-trapping-math (selects may
// evaluate both sides) and -ffp-contract=off.
void BONDED_KERNEL_NAME(const BondedKernelInput& in, BondedKernelOutput& out, int begin, int end) {
    const int* __restrict pairOf = in.pair;
    const int* __restrict first = in.arrays.first;
    const int* __restrict second = in.arrays.second;
    const int* __restrict bondOf = in.bond;
    const double* __restrict x = in.arrays.position;
    const double* __restrict v = in.arrays.velocity;
    const double* __restrict w = in.arrays.spin;
    const double* __restrict radius = in.arrays.radius;
    const double* __restrict mass = in.arrays.mass;
    const double* __restrict formDistance = in.formDistance;
    const double* __restrict relaxedDistance = in.relaxedDistance;
    const double* __restrict breakForce = in.breakForce;
    const double* __restrict history = in.arrays.history;
    double* __restrict fx = out.fx.data();
    double* __restrict fy = out.fy.data();
    double* __restrict fz = out.fz.data();
    double* __restrict ax = out.ax.data();
    double* __restrict ay = out.ay.data();
    double* __restrict az = out.az.data();
    double* __restrict appliedOut = out.applied.data();
    double* __restrict stiffnessOut = out.stiffness.data();
    double* __restrict mEffOut = out.mEff.data();
    double* __restrict distOut = out.dist.data();
    double* __restrict xi0Out = out.xi0.data();
    double* __restrict xi1Out = out.xi1.data();
    double* __restrict xi2Out = out.xi2.data();
    double* __restrict brokeOut = out.broke.data();
    double* __restrict reformsOut = out.reforms.data();
    const double k = in.k, a = in.a, A = in.A, zeta = in.dampingRatio, mu = in.friction, dt = in.dt;
    const double reformLimit = in.reformLimit;
    double minMassPerStiffness = std::numeric_limits<double>::infinity();
    for (const EntryRange range : wholeVectors(begin, end)) {
#pragma omp simd reduction(min : minMassPerStiffness)
        for (int e = range.from; e < range.to; ++e) {
            const int c = pairOf[e];
            const int i = first[c], j = second[c], b = bondOf[c];
            // Geometry: d = x_j − x_i, n = d/|d|, v_rel = v_i − v_j + (R_i·ω_i + R_j·ω_j) × n.
            const double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1],
                         dz = x[3 * j + 2] - x[3 * i + 2];
            const double ri = radius[i], rj = radius[j];
            const double touching = ri + rj;  // S
            const double r = std::sqrt((dx * dx + dy * dy) + dz * dz);
            const double nx = dx / r, ny = dy / r, nz = dz / r;
            const double sx = ri * w[3 * i] + rj * w[3 * j],
                         sy = ri * w[3 * i + 1] + rj * w[3 * j + 1],
                         sz = ri * w[3 * i + 2] + rj * w[3 * j + 2];
            const double vx = (v[3 * i] - v[3 * j]) + (sy * nz - sz * ny);
            const double vy = (v[3 * i + 1] - v[3 * j + 1]) + (sz * nx - sx * nz);
            const double vz = (v[3 * i + 2] - v[3 * j + 2]) + (sx * ny - sy * nx);
            const double mi = mass[i], mj = mass[j];
            const double mEff = mi * mj / (mi + mj);
            // Bond force (bond_law.h, bondForce): Eq. 1 at the branch's overlap, smoothed by L.
            const double rf = formDistance[b], rr = relaxedDistance[b];
            const double width = rr - rf;
            const bool compressed = r <= rr;
            const double overlap = compressed ? touching - r : (touching - rr) + (r - rr);
            const double ex = reproducibleExp(a * overlap);
            const double f = k * overlap + A * (ex - 1.0);
            const double fPrime = k + A * a * ex;
            const double sign = compressed ? 1.0 : -1.0;
            const double fromRest = std::abs(r - rr);
            const bool smoothed = (width > 0.0) & (fromRest < width) & ((r > rf) | !compressed);
            const double L = fromRest / width;
            const double applied = smoothed ? sign * f * L : sign * f;
            const double stiffness = smoothed ? fPrime * L + f / width : fPrime;
            const double rRate = -((vx * nx + vy * ny) + vz * nz);  // dr/dt
            const bool broke = (applied < 0.0) & (-applied > breakForce[b]);
            // Plastic unloading: B' = 1 plus the viscous term −c·ṙ, c = ζ·2·√(m_eff·k_eff).
            const double normal = applied - zeta * 2.0 * std::sqrt(mEff * stiffness) * rRate;
            // Cundall–Strack friction (friction.h, tangentialForce) while r < S.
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
            t0 = t0 + (vx + rRate * nx) * dt;
            t1 = t1 + (vy + rRate * ny) * dt;
            t2 = t2 + (vz + rRate * nz) * dt;
            const double kt = 2.0 / 7.0 * fPrime;
            double g0 = -kt * t0, g1 = -kt * t1, g2 = -kt * t2;
            const double cap = mu * std::abs(applied);
            const double ftLength2 = (g0 * g0 + g1 * g1) + g2 * g2;
            const bool slips = ftLength2 > cap * cap;
            const double toCap = cap / std::sqrt(ftLength2);
            g0 = slips ? g0 * toCap : g0;
            g1 = slips ? g1 * toCap : g1;
            g2 = slips ? g2 * toCap : g2;
            t0 = slips ? -g0 / kt : t0;
            t1 = slips ? -g1 / kt : t1;
            t2 = slips ? -g2 / kt : t2;
            const bool rubs = r < touching;
            g0 = rubs ? g0 : 0.0;
            g1 = rubs ? g1 : 0.0;
            g2 = rubs ? g2 : 0.0;
            // A broken bond carries nothing this step and leaves ξ as it was.
            xi0Out[e] = broke ? h0 : (rubs ? t0 : 0.0);
            xi1Out[e] = broke ? h1 : (rubs ? t1 : 0.0);
            xi2Out[e] = broke ? h2 : (rubs ? t2 : 0.0);
            fx[e] = broke ? 0.0 : -normal * nx + g0;
            fy[e] = broke ? 0.0 : -normal * ny + g1;
            fz[e] = broke ? 0.0 : -normal * nz + g2;
            ax[e] = broke ? 0.0 : ny * g2 - nz * g1;
            ay[e] = broke ? 0.0 : nz * g0 - nx * g2;
            az[e] = broke ? 0.0 : nx * g1 - ny * g0;
            appliedOut[e] = broke ? 0.0 : applied;
            stiffnessOut[e] = stiffness;
            mEffOut[e] = mEff;
            distOut[e] = r;
            brokeOut[e] = broke ? 1.0 : 0.0;
            // bondReforms (bond_law.h, Eq. 4): pressed below B_lim·R_f + (1 − B_lim)·S.
            reformsOut[e] =
                !broke & (r < reformLimit * rf + (1.0 - reformLimit) * touching) ? 1.0 : 0.0;
            // The step limit's m_eff/k_eff (time_step.h, massPerStiffness), its minimum over the
            // entries but those with coincident centres (the scalar path skips them).
            const double q =
                stiffness > 0.0 ? mEff / stiffness : std::numeric_limits<double>::infinity();
            minMassPerStiffness = (r != 0.0) & (q < minMassPerStiffness) ? q : minMassPerStiffness;
        }
    }
    out.minMassPerStiffness = minMassPerStiffness;
}
