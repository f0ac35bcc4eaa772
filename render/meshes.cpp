#include "render/meshes.hpp"

#include <cmath>
#include <numbers>

namespace quadplan::render {
namespace {

void add_vertex(Mesh& m, double x, double y, double z, double nx, double ny, double nz) {
  for (double v : {x, y, z, nx, ny, nz}) m.vertices.push_back(static_cast<float>(v));
}

std::uint32_t vertex_count(const Mesh& m) {
  return static_cast<std::uint32_t>(m.vertices.size() / 6);
}

void add_quad(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
}

}  // namespace

Mesh unit_cylinder(int slices, bool caps) {
  Mesh m;
  // The side: its own vertices, so normals are radial there and axial on the caps.
  for (int j = 0; j <= slices; ++j) {
    const double phi = 2 * std::numbers::pi * j / slices, x = std::cos(phi), y = std::sin(phi);
    add_vertex(m, x, y, 0, x, y, 0);
    add_vertex(m, x, y, 1, x, y, 0);
  }
  for (int j = 0; j < slices; ++j) {
    const auto a = static_cast<std::uint32_t>(2 * j);
    add_quad(m, a, a + 2, a + 3, a + 1);
  }
  for (int cap = 0; caps && cap < 2; ++cap) {
    const double nz = cap == 0 ? -1.0 : 1.0;
    const std::uint32_t centre = vertex_count(m);
    add_vertex(m, 0, 0, cap, 0, 0, nz);
    for (int j = 0; j <= slices; ++j) {
      const double phi = 2 * std::numbers::pi * j / slices;
      add_vertex(m, std::cos(phi), std::sin(phi), cap, 0, 0, nz);
    }
    for (int j = 0; j < slices; ++j) {
      m.indices.insert(m.indices.end(), {centre, centre + 1 + j, centre + 2 + j});
    }
  }
  return m;
}

}  // namespace quadplan::render
