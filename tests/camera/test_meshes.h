// Meshes built in code for the camera's tests and benchmark: boxes, quads, icospheres.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "oe3d/io/mesh.h"

namespace oe3d::testing {

// Appends a triangle (a, b, c) of new vertices, with `colour`.
inline void AddTriangle(io::TriangleMesh& mesh, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                        const Eigen::Vector3f& c,
                        std::array<std::uint8_t, 3> colour = {128, 128, 128}) {
    const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), {a, b, c});
    mesh.faces.push_back({first, first + 1, first + 2});
    mesh.face_colours.push_back(colour);
}

// The quad a b c d (in order around it) as the triangles (a, b, c) and (a, c, d).
inline void AddQuad(io::TriangleMesh& mesh, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                    const Eigen::Vector3f& c, const Eigen::Vector3f& d,
                    std::array<std::uint8_t, 3> colour = {128, 128, 128}) {
    const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), {a, b, c, d});
    mesh.faces.push_back({first, first + 1, first + 2});
    mesh.faces.push_back({first, first + 2, first + 3});
    mesh.face_colours.insert(mesh.face_colours.end(), {colour, colour});
}

// An axis-aligned box, 8 shared vertices and 12 triangles wound outward; the top face (z = hi.z)
// has `top`, the other faces `sides`.
inline io::TriangleMesh Box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
                            std::array<std::uint8_t, 3> top = {200, 30, 30},
                            std::array<std::uint8_t, 3> sides = {30, 30, 200}) {
    io::TriangleMesh mesh;
    for (int i = 0; i < 8; ++i) {
        mesh.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                                   (i & 4) ? hi.z() : lo.z());
    }
    // Each face as a quad wound counter-clockwise seen from outside.
    const std::array<std::array<std::uint32_t, 4>, 6> quads = {{
        {4, 5, 7, 6},  // z = hi (top)
        {0, 2, 3, 1},  // z = lo
        {0, 1, 5, 4},  // y = lo
        {2, 6, 7, 3},  // y = hi
        {0, 4, 6, 2},  // x = lo
        {1, 3, 7, 5},  // x = hi
    }};
    for (std::size_t q = 0; q < quads.size(); ++q) {
        const auto& v = quads[q];
        mesh.faces.push_back({v[0], v[1], v[2]});
        mesh.faces.push_back({v[0], v[2], v[3]});
        const auto colour = q == 0 ? top : sides;
        mesh.face_colours.insert(mesh.face_colours.end(), {colour, colour});
    }
    return mesh;
}

// A geodesic sphere: an icosahedron subdivided `levels` times (20 * 4^levels triangles, shared
// vertices), centred at `centre`.
inline io::TriangleMesh IcoSphere(const Eigen::Vector3f& centre, float radius, int levels) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<Eigen::Vector3f> unit = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                         {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                         {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& v : unit) v.normalize();
    std::vector<std::array<std::uint32_t, 3>> faces = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
        const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            const auto found = midpoints.find(key);
            if (found != midpoints.end()) return found->second;
            unit.push_back((unit[a] + unit[b]).normalized());
            const auto index = static_cast<std::uint32_t>(unit.size() - 1);
            midpoints.emplace(key, index);
            return index;
        };
        std::vector<std::array<std::uint32_t, 3>> finer;
        for (const auto& f : faces) {
            const std::uint32_t ab = midpoint(f[0], f[1]);
            const std::uint32_t bc = midpoint(f[1], f[2]);
            const std::uint32_t ca = midpoint(f[2], f[0]);
            finer.push_back({f[0], ab, ca});
            finer.push_back({f[1], bc, ab});
            finer.push_back({f[2], ca, bc});
            finer.push_back({ab, bc, ca});
        }
        faces = std::move(finer);
    }
    io::TriangleMesh mesh;
    for (const auto& v : unit) mesh.vertices.push_back(centre + radius * v);
    mesh.faces = std::move(faces);
    // A colour that varies over the sphere, so that colour histograms have something to see.
    for (const auto& f : mesh.faces) {
        const Eigen::Vector3f n = (unit[f[0]] + unit[f[1]] + unit[f[2]]).normalized();
        const auto channel = [](float x) { return static_cast<std::uint8_t>(127.5f * (x + 1.0f)); };
        mesh.face_colours.push_back({channel(n.x()), channel(n.y()), channel(n.z())});
    }
    return mesh;
}

}  // namespace oe3d::testing
