// Unit meshes, built on the CPU and placed by a model matrix when drawn.
#pragma once

#include <cstdint>
#include <vector>

namespace quadplan::render {

struct Mesh {
  std::vector<float> vertices;         // x y z nx ny nz, interleaved
  std::vector<std::uint32_t> indices;  // triangles
};

// Cylinder of radius 1 from z = 0 to z = 1, closed at both ends if `caps`. (Spheres are not
// meshes: they are ray-cast, see shader.hpp.)
Mesh unit_cylinder(int slices, bool caps);

}  // namespace quadplan::render
