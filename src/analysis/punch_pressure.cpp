// analysis/punch_pressure.cpp — ring averages and contact-patch maps of a punch face's pressure.
#include "analysis/punch_pressure.h"

#include <algorithm>
#include <cmath>

#include "core/constants.h"

namespace tabletsim {

PunchPressure punchPressure(const ContactNetwork& network, int wall, double faceRadius,
                            const std::vector<double>& radiusById, int rings, int pixels) {
    PunchPressure out;
    out.faceRadius = faceRadius;
    out.pixels = pixels;
    out.pixelSize = 2.0 * faceRadius / pixels;
    for (int k = 0; k <= rings; ++k) out.ringEdge.push_back(faceRadius * k / rings);
    out.ringPressure.assign(rings, 0.0);
    out.map.assign(static_cast<size_t>(pixels) * pixels, 0.0);
    constexpr int kSamples = 4;  // per pixel side
    const double h = out.pixelSize;
    for (const ContactForce& c : network.contacts) {
        if (c.wall != wall || c.normalForce <= 0.0) continue;
        out.force += c.normalForce;
        const double r = std::hypot(c.point.x(), c.point.y());
        const int ring = std::min(rings - 1, static_cast<int>(r / faceRadius * rings));
        out.ringPressure[ring] += c.normalForce;
        // The contact circle: where the sphere cuts the plane.
        const double rp = radiusById[c.idA];
        const double delta = std::min(c.overlap, rp);
        const double a = std::sqrt(std::max(0.0, delta * (2.0 * rp - delta)));
        auto pixelOf = [&](double x) {
            return std::clamp(static_cast<int>((x + faceRadius) / h), 0, pixels - 1);
        };
        const int i0 = pixelOf(c.point.x() - a), i1 = pixelOf(c.point.x() + a);
        const int j0 = pixelOf(c.point.y() - a), j1 = pixelOf(c.point.y() + a);
        // The share of the patch's sample points in each pixel of its bounding box.
        std::vector<int> inside;
        int total = 0;
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
                int count = 0;
                for (int sj = 0; sj < kSamples; ++sj)
                    for (int si = 0; si < kSamples; ++si) {
                        const double dx =
                            -faceRadius + (i + (si + 0.5) / kSamples) * h - c.point.x();
                        const double dy =
                            -faceRadius + (j + (sj + 0.5) / kSamples) * h - c.point.y();
                        count += dx * dx + dy * dy < a * a;
                    }
                inside.push_back(count);
                total += count;
            }
        const double pixelArea = h * h;
        if (total == 0) {  // a patch smaller than the samples: all of it in its centre's pixel
            out.map[static_cast<size_t>(pixelOf(c.point.y())) * pixels + pixelOf(c.point.x())] +=
                c.normalForce / pixelArea;
            continue;
        }
        int k = 0;
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i, ++k)
                out.map[static_cast<size_t>(j) * pixels + i] +=
                    c.normalForce * inside[k] / total / pixelArea;
    }
    for (int k = 0; k < rings; ++k) {
        const double area =
            kPi * (out.ringEdge[k + 1] * out.ringEdge[k + 1] - out.ringEdge[k] * out.ringEdge[k]);
        out.ringPressure[k] /= area;
    }
    return out;
}

}  // namespace tabletsim
