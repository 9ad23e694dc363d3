// core/constants.h — mathematical constants and the sphere volume, for code without Eigen (the
// vector kernels) as for the rest.
#pragma once

namespace tabletsim {

constexpr double kPi = 3.14159265358979323846;

/// Volume of a sphere of radius r [m^3].
inline double sphereVolume(double r) {
    return 4.0 / 3.0 * kPi * r * r * r;
}

}  // namespace tabletsim
