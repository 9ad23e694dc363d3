// engine/force_pass_particles.cpp — the finishing of a thread's particles: each particle's pair
// sums (from the per-pair buffers where there is no scatter), its wall contacts, gravity, then the
// closing half kick.
#include <algorithm>

#include "engine/force_pass_thread.h"

namespace tabletsim {

namespace {

/// The wall kernel's entry k (from its block's first) as wallContact returns it; t counts the
/// block's touching entries taken so far. Takes over ξ and δ_max, or resets them when apart, as
/// wallContact does; a disabled wall leaves them.
[[gnu::always_inline]] inline ContactResult wallKernelResult(const WallKernelOutput& o, int k,
                                                             int& t, double mass,
                                                             ContactHistory& h) {
    if (o.status[k] == 0.0) return {};
    if (o.status[k] == 1.0) {
        h = ContactHistory{};
        return {};
    }
    const int u = t++;
    h.tangential = Vec3(o.xi0[u], o.xi1[u], o.xi2[u]);
    h.maxOverlap = o.maxOverlap[u];
    ContactResult out;
    out.force = Vec3(o.fx[u], o.fy[u], o.fz[u]);
    out.torqueAxis = Vec3(o.ax[u], o.ay[u], o.az[u]);
    out.normalForce = o.normal[u];
    out.effectiveMass = mass;
    out.stiffness = o.stiffness[u];
    return out;
}

}  // namespace

/// Particles [i0, i1), at most kParticleBlock of them, whose pair sums are complete: in a fixed
/// order their incoming pairs, their own rows, walls, gravity; then the kick. With the kernels the
/// block's wall contacts are first evaluated in vector lanes, and the loop takes each result where
/// it would have called wallContact.
void ForcePassThread::finishParticles(int i0, int i1) {
    ParticleStore& p = mP;
    const PairList& pl = mPairs;
    const WallContactList& wc = mState.wallContacts;
    const int k0 = wc.start[i0];
    const KeptHistories kept(mPlan.keepHistories, mState.wallContacts.history, wc.start[i1] - k0,
                             [k0](int q) { return k0 + q; });
    WallKernelOutput* walls = nullptr;
    int nextWallTouch = 0;
    if (mPlan.pairKernels) {
        walls = &mCache.wallBlocksPerThread[mT];
        const int k1 = wc.start[i1];
        for (int i = i0; i < i1; ++i)
            for (int k = wc.start[i]; k < wc.start[i + 1]; ++k) mCache.wallEntryParticle[k] = i;
        if (walls->status.size() < static_cast<size_t>(k1 - k0)) walls->resize(k1 - k0);
        kernels().wallContacts(mIn.walls, *walls, k0, k1);
    }
    for (int i = i0; i < i1; ++i) {
        Vec3 f = Vec3::Zero();
        Vec3 axisSum = Vec3::Zero();
        if (mPlan.scatter) {  // the pair loop summed forces and contact counts already
            f = p.force.col(i);
            axisSum = p.torque.col(i);
        } else {
            int touching = 0;
            for (int k = pl.incomingStart[i]; k < pl.incomingStart[i + 1]; ++k) {
                const int c = pl.incoming[k];
                f -= mCache.pairForce.col(c);
                axisSum += mCache.pairTorqueAxis.col(c);
                touching += mCache.pairTouching[c];
            }
            for (int c = pl.rowStart[i]; c < pl.rowStart[i + 1]; ++c) {
                f += mCache.pairForce.col(c);
                axisSum += mCache.pairTorqueAxis.col(c);
                touching += mCache.pairTouching[c];
            }
            mCache.coordination[i] = touching;
        }
        Vec3 torque = p.radius[i] * axisSum;
        // Only the walls within reach (the others are out of contact, with zero history).
        for (int k = wc.start[i]; k < wc.start[i + 1]; ++k) {
            const int w = wc.wall[k];
            ContactHistory& h = mState.wallContacts.history[k];
            const ContactResult r =
                walls ? wallKernelResult(*walls, k - k0, nextWallTouch, p.mass[i], h)
                      : wallContact(mModel, mState.walls[w], p, i, mIn.dt, h);
            f += r.force;
            torque += p.radius[i] * r.torqueAxis;
            if (r.normalForce != 0.0 || !r.force.isZero())
                mWallTouches.push_back({p.id[i], w, -r.force, r.normalForce});
            mLimit.add(r.effectiveMass, r.stiffness);
        }
        f += p.mass[i] * mModel.gravity;
        p.force.col(i) = f;
        p.torque.col(i) = torque;
    }
    // The block's kick, its divisions in vector lanes (kickVelocities), or as these Eigen
    // expressions, whose bits the kernel gives.
    const double kick = mIn.kick;
    if (mPlan.motionKernels) {
        const MotionArrays motion{
            p.velocity.data(), p.angularVelocity.data(), nullptr, p.force.data(), p.torque.data(),
            p.mass.data(),     p.inertia.data(),         nullptr};
        mFastest2 = std::max(mFastest2, kernels().kickVelocities(motion, kick, i0, i1));
    } else {
        for (int i = i0; i < i1; ++i) {
            p.velocity.col(i) += kick * p.force.col(i) / p.mass[i];
            p.angularVelocity.col(i) += kick * p.torque.col(i) / p.inertia[i];
            mFastest2 = std::max(mFastest2, p.velocity.col(i).squaredNorm());
        }
    }
}

/// With the scatter, finishes whole blocks of the particles below `ready`, and the rest too if
/// `all`. This thread's pair loop takes the rows of exactly the particles it finishes (all of
/// them without a team, its segment in a team), and a particle's sums are complete once the loop
/// has passed its row: its incoming pairs lie in lower rows, and its crossing pairs' results are
/// taken in its row (their partners' threads have read the particle by then). Nothing later reads
/// the velocities the kick changes: later rows' owners and partners have higher indices. So the
/// loop finishes the particles behind it while the rows' evaluation has their lines in the cache,
/// and no thread waits for another.
void ForcePassThread::finishBelow(int ready, bool all) {
    while (ready - mFinishedUpTo >= kParticleBlock || (all && mFinishedUpTo < ready)) {
        const int i1 = std::min(ready, mFinishedUpTo + kParticleBlock);
        finishParticles(mFinishedUpTo, i1);
        mFinishedUpTo = i1;
    }
}

/// After the pair loop's block ending before pair c1: with the scatter, whole blocks of the
/// particles whose rows lie before c1 (below pair c1's owner; to the segment's end after its last
/// block).
void ForcePassThread::finishBeforePair(int c1) {
    if (!mPlan.scatter) return;
    finishBelow(c1 < mPairEnd ? mPairs.first[c1] : mCache.scatterSegment[mT + 1], false);
}

/// Without the scatter, once every thread's pairs are stored: this thread's range of the
/// particle split's blocks.
void ForcePassThread::finishParticleRange() {
    const int n = mP.size();
    const BlockRange range =
        rangeOfThisThread(mCache.particleSplit, mIn.particleBlocks, mT, mThreads);
    const int iEnd = std::min(n, range.end * kParticleBlock);
    for (int i0 = range.begin * kParticleBlock; i0 < iEnd; i0 += kParticleBlock)
        finishParticles(i0, std::min(iEnd, i0 + kParticleBlock));
    if (mPlan.team()) mCache.particleSplit.seconds[mT] = omp_get_wtime() - range.start;
}

}  // namespace tabletsim
