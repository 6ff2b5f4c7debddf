// Directions around a unit normal, for the code that traces rays from surfaces (the reference tracer, the
// region transport): one formula for float and double vectors.
#pragma once
#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace skelgi {

// Orthonormal basis (t, b) around unit n (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
template <class T>
void orthonormal_basis(glm::vec<3, T> n, glm::vec<3, T>& t, glm::vec<3, T>& b) {
    const T sign = std::copysign(T(1), n.z);
    const T a = T(-1) / (sign + n.z);
    const T c = n.x * n.y * a;
    t = glm::vec<3, T>(T(1) + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = glm::vec<3, T>(c, sign + n.y * n.y * a, -n.y);
}

// The cosine-weighted direction around unit n for the point (u1, u2) of the unit square (Malley's method:
// the unit disc lifted to the hemisphere).
template <class T>
glm::vec<3, T> cosine_direction(glm::vec<3, T> n, T u1, T u2) {
    glm::vec<3, T> t, b;
    orthonormal_basis(n, t, b);
    const T r = std::sqrt(u1);
    const T phi = T(2) * T(3.14159265358979323846) * u2;
    const T z = std::sqrt(std::max(T(0), T(1) - u1));
    return glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * z);
}

}  // namespace skelgi
