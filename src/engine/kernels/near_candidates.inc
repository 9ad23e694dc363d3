// engine/kernels/near_candidates.inc — the neighbour search's distance test as a vector loop
// (KernelTable::nearCandidates), included by variant.inc once per instruction set: the candidates of each run of the cell-ordered copies are tested
// kNeighborLanes at a time (whole vectors; the copies are padded so that the last run may read
// past its end), and the hits compressed in order without a branch. The test is the scalar one,
// (dx² + dy²) + dz² < (R_i + R_k + skin)² with the id above i's, so every variant finds the same
// candidates.
int nearCandidates(const NeighborCandidates& c, const NeighborQuery& q, const int* runBegin,
                         const int* runEnd, int runs, int* __restrict hit) {
    const double* __restrict cx = c.x;
    const double* __restrict cy = c.y;
    const double* __restrict cz = c.z;
    const double* __restrict cr = c.radius;
    const std::int32_t* __restrict cid = c.id;
    const double xi = q.x, yi = q.y, zi = q.z, ri = q.radius, skin = q.skin;
    const std::int32_t idi = q.id;
    int found = 0;
    for (int run = 0; run < runs; ++run) {
        const int k1 = runEnd[run];
        for (int k0 = runBegin[run]; k0 < k1; k0 += kNeighborLanes) {
            int near[kNeighborLanes];
#pragma omp simd
            for (int l = 0; l < kNeighborLanes; ++l) {
                const int k = k0 + l;
                const double dx = cx[k] - xi, dy = cy[k] - yi, dz = cz[k] - zi;
                const double range = ri + cr[k] + skin;
                const bool inRange = (dx * dx + dy * dy) + dz * dz < range * range;
                near[l] = inRange & (cid[k] > idi) & (k < k1);
            }
            for (int l = 0; l < kNeighborLanes; ++l) {
                hit[found] = k0 + l;
                found += near[l];
            }
        }
    }
    return found;
}
