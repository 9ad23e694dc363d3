// state/bond_store.h — bonds as a structure of arrays keyed by the particle id pair, and the break
// log.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "model/bond_law.h"

namespace tabletsim {

/// One bond that broke: when, between whom, where, how strong it was.
struct BrokenBond {
    double time = 0.0;             ///< [s]
    ParticleId idA = 0, idB = 0;   ///< lower, higher id
    Vec3 position = Vec3::Zero();  ///< midpoint of the centres [m]
    double breakForce = 0.0;       ///< F_BMax [N]
};

/// Live bonds. Index order is incidental (rebuilt when dead bonds are compacted); outputs sort by
/// key.
struct BondStore {
    std::vector<std::uint64_t> key;       ///< pairKey(idA, idB)
    std::vector<ParticleId> idA, idB;     ///< lower, higher id
    std::vector<double> formDistance;     ///< R_f [m]
    std::vector<double> relaxedDistance;  ///< R_r [m]
    std::vector<double> area;             ///< A_s [m²]
    std::vector<double> breakForce;       ///< F_BMax [N]
    std::vector<double> formTime;         ///< time of the first forming [s]
    std::vector<int> reformCount;         ///< re-formings under Eq. 4
    std::vector<double> force;            ///< current bond force, + repulsive [N]
    std::vector<std::uint8_t> alive;      ///< 0 once broken, until compaction

    std::int64_t formed = 0;    ///< bonds formed so far
    std::int64_t reformed = 0;  ///< re-formings so far
    std::int64_t broken = 0;    ///< bonds broken so far
    std::vector<BrokenBond> brokenLog;

    int size() const { return static_cast<int>(key.size()); }
    int aliveCount() const {
        int n = 0;
        for (std::uint8_t a : alive) n += a;
        return n;
    }
    BondShape shape(int b) const {
        return {formDistance[b], relaxedDistance[b], area[b], breakForce[b]};
    }
    void setShape(int b, const BondShape& s) {
        formDistance[b] = s.formDistance;
        relaxedDistance[b] = s.relaxedDistance;
        area[b] = s.area;
        breakForce[b] = s.breakForce;
    }
    int add(ParticleId a, ParticleId b, const BondShape& s, double t) {
        key.push_back(pairKey(a, b));
        idA.push_back(a < b ? a : b);
        idB.push_back(a < b ? b : a);
        formDistance.push_back(s.formDistance);
        relaxedDistance.push_back(s.relaxedDistance);
        area.push_back(s.area);
        breakForce.push_back(s.breakForce);
        formTime.push_back(t);
        reformCount.push_back(0);
        force.push_back(0.0);
        alive.push_back(1);
        return size() - 1;
    }
    /// Removes dead bonds; returns old index → new index (−1 for removed).
    std::vector<int> compact() {
        std::vector<int> map(key.size(), -1);
        int k = 0;
        for (int b = 0; b < size(); ++b) {
            if (!alive[b]) continue;
            map[b] = k;
            key[k] = key[b];
            idA[k] = idA[b];
            idB[k] = idB[b];
            formDistance[k] = formDistance[b];
            relaxedDistance[k] = relaxedDistance[b];
            area[k] = area[b];
            breakForce[k] = breakForce[b];
            formTime[k] = formTime[b];
            reformCount[k] = reformCount[b];
            force[k] = force[b];
            alive[k] = 1;
            ++k;
        }
        for (auto* v : {&formDistance, &relaxedDistance, &area, &breakForce, &formTime, &force})
            v->resize(k);
        key.resize(k);
        idA.resize(k);
        idB.resize(k);
        reformCount.resize(k);
        alive.resize(k);
        return map;
    }
    /// Live bond indices in key order: the order of every sum and output over bonds.
    std::vector<int> byKey() const {
        std::vector<int> order;
        order.reserve(key.size());
        for (int b = 0; b < size(); ++b)
            if (alive[b]) order.push_back(b);
        std::sort(order.begin(), order.end(), [&](int x, int y) { return key[x] < key[y]; });
        return order;
    }
    /// Σ F_BMax over live bonds, summed in key order (deterministic) [N].
    double totalBreakForce() const {
        double sum = 0.0;
        for (int b : byKey()) sum += breakForce[b];
        return sum;
    }
};

}  // namespace tabletsim
