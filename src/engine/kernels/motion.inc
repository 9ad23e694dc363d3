// engine/kernels/motion.inc — velocity Verlet's half-kicks and drift over a range of particles
// (KernelTable::kickAndDrift, kickVelocities), included by variant.inc once per instruction set.
// The operations are the engine's Eigen expressions, coefficient by coefficient and in their
// order, and a vector lane rounds each one as a scalar does, so every variant gives the same bits.

/// One particle's half-kick, v += (k·F)/m and ω += (k·T)/I [m/s], [1/s], its coefficients from x
/// on; returns the new velocity in (vx, vy, vz).
[[gnu::always_inline]] inline void kickParticle(double* __restrict velocity,
                                                double* __restrict spin,
                                                const double* __restrict force,
                                                const double* __restrict torque, double m,
                                                double inertiaI, double kick, std::ptrdiff_t x,
                                                double& vx, double& vy, double& vz) {
    const std::ptrdiff_t y = x + 1, z = x + 2;
    vx = velocity[x] + kick * force[x] / m;
    vy = velocity[y] + kick * force[y] / m;
    vz = velocity[z] + kick * force[z] / m;
    velocity[x] = vx;
    velocity[y] = vy;
    velocity[z] = vz;
    spin[x] = spin[x] + kick * torque[x] / inertiaI;
    spin[y] = spin[y] + kick * torque[y] / inertiaI;
    spin[z] = spin[z] + kick * torque[z] / inertiaI;
}

DriftMeasure kickAndDrift(const MotionArrays& a, const double* centre, double half, double dt,
                               int begin, int end) {
    double* __restrict velocity = a.velocity;
    double* __restrict spin = a.spin;
    double* __restrict position = a.position;
    const double* __restrict force = a.force;
    const double* __restrict torque = a.torque;
    const double* __restrict mass = a.mass;
    const double* __restrict inertia = a.inertia;
    const double* __restrict reference = a.reference;
    const double cx = centre[0], cy = centre[1], cz = centre[2];
    double offCentre = 0.0, fastest = 0.0;
    double lowX = DriftMeasure::kInfinity, lowY = lowX, lowZ = lowX;
    double highX = -DriftMeasure::kInfinity, highY = highX, highZ = highX;
#pragma omp simd reduction(max                                        \
                           : offCentre, fastest, highX, highY, highZ) \
    reduction(min                                                     \
              : lowX, lowY, lowZ)
    for (int i = begin; i < end; ++i) {
        const std::ptrdiff_t x = 3 * static_cast<std::ptrdiff_t>(i), y = x + 1, z = x + 2;
        double vx, vy, vz;
        kickParticle(velocity, spin, force, torque, mass[i], inertia[i], half, x, vx, vy, vz);
        // x += Δt·v [m]
        const double px = position[x] + dt * vx;
        const double py = position[y] + dt * vy;
        const double pz = position[z] + dt * vz;
        position[x] = px;
        position[y] = py;
        position[z] = pz;
        // d = x − x_ref [m], its range, and |d − c|², |v|², summed as Eigen's squaredNorm sums a
        // 3-vector [m²], [m²/s²]
        const double dx = px - reference[x], dy = py - reference[y], dz = pz - reference[z];
        lowX = dx < lowX ? dx : lowX;
        lowY = dy < lowY ? dy : lowY;
        lowZ = dz < lowZ ? dz : lowZ;
        highX = highX < dx ? dx : highX;
        highY = highY < dy ? dy : highY;
        highZ = highZ < dz ? dz : highZ;
        const double ex = dx - cx, ey = dy - cy, ez = dz - cz;
        const double off2 = (ex * ex + ey * ey) + ez * ez;
        offCentre = offCentre < off2 ? off2 : offCentre;
        const double speed2 = (vx * vx + vy * vy) + vz * vz;
        fastest = fastest < speed2 ? speed2 : fastest;
    }
    DriftMeasure m;
    m.offCentre2 = offCentre;
    m.fastest2 = fastest;
    m.low[0] = lowX;
    m.low[1] = lowY;
    m.low[2] = lowZ;
    m.high[0] = highX;
    m.high[1] = highY;
    m.high[2] = highZ;
    return m;
}

double kickVelocities(const MotionArrays& a, double kick, int begin, int end) {
    double* __restrict velocity = a.velocity;
    double* __restrict spin = a.spin;
    const double* __restrict force = a.force;
    const double* __restrict torque = a.torque;
    const double* __restrict mass = a.mass;
    const double* __restrict inertia = a.inertia;
    double largest = 0.0;
#pragma omp simd reduction(max : largest)
    for (int i = begin; i < end; ++i) {
        const std::ptrdiff_t x = 3 * static_cast<std::ptrdiff_t>(i);
        double vx, vy, vz;
        kickParticle(velocity, spin, force, torque, mass[i], inertia[i], kick, x, vx, vy, vz);
        // |v|², summed as Eigen's squaredNorm sums a 3-vector [m²/s²]
        const double speed2 = (vx * vx + vy * vy) + vz * vz;
        largest = largest < speed2 ? speed2 : largest;
    }
    return largest;
}
