// engine/kernels/bonded_pairs.inc — the bonded kernel (KernelTable::bondedPairs), included by
// variant.inc once per instruction set: each lane evaluates the geometry as the scalar
// bondedPairForce computes it and the bonded pair through the same bondedPairLane
// (engine/contact.h, model/bond_law.h), then the step limit's massPerStiffness, so every variant
// gives the scalar path's bits. Branch-free: every condition is a select.
/// One sweep over [begin, end) with the pressed branch's repulsion fixed at compile time, so the
/// elastic sweep evaluates no unloading line (bonds.repulsion, bond_law.h); returns the step
/// limit's least m_eff/k_eff.
template <bool PlasticRepulsion>
double bondedSweep(const BondedKernelInput& in, BondedKernelOutput& out, int begin, int end) {
    const int* __restrict pairOf = in.pair;
    const int* __restrict first = in.arrays.first;
    const int* __restrict second = in.arrays.second;
    const int* __restrict bondOf = in.bondOfPair;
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
    const ContactLaw law = in.law;
    const BondParams bond = in.bond;
    const double mu = in.friction, dt = in.dt;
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
            const Lane3 vRel = pairContactVelocity(v, w, i, j, ri, rj, nx, ny, nz);
            const double mi = mass[i], mj = mass[j];
            const double mEff = mi * mj / (mi + mj);
            // Plastic unloading: B' = 1 and the bond's viscous damping (bondedPairLane).
            const BondedPair lane = bondedPairLane(
                law, bond, false, PlasticRepulsion, mu, touching, formDistance[b],
                relaxedDistance[b], breakForce[b], r, nx, ny, nz, vRel.x, vRel.y, vRel.z, mEff,
                history[4 * c], history[4 * c + 1], history[4 * c + 2], dt);
            const double stiffness = lane.stiffness;
            xi0Out[e] = lane.xi0;
            xi1Out[e] = lane.xi1;
            xi2Out[e] = lane.xi2;
            fx[e] = lane.fx;
            fy[e] = lane.fy;
            fz[e] = lane.fz;
            ax[e] = lane.ax;
            ay[e] = lane.ay;
            az[e] = lane.az;
            appliedOut[e] = lane.applied;
            stiffnessOut[e] = stiffness;
            mEffOut[e] = mEff;
            distOut[e] = r;
            brokeOut[e] = lane.broke ? 1.0 : 0.0;
            reformsOut[e] = lane.reforms ? 1.0 : 0.0;
            // The step limit's m_eff/k_eff (time_step.h, massPerStiffness), its minimum over the
            // entries but those with coincident centres (the scalar path skips them).
            const double q =
                stiffness > 0.0 ? mEff / stiffness : std::numeric_limits<double>::infinity();
            minMassPerStiffness = (r != 0.0) & (q < minMassPerStiffness) ? q : minMassPerStiffness;
        }
    }
    return minMassPerStiffness;
}

void bondedPairs(const BondedKernelInput& in, BondedKernelOutput& out, int begin, int end) {
    out.minMassPerStiffness = in.bond.repulsion == BondRepulsion::kPlastic
                                  ? bondedSweep<true>(in, out, begin, end)
                                  : bondedSweep<false>(in, out, begin, end);
}
