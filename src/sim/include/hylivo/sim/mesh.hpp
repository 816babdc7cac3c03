#pragma once
// Triangle meshes of the simulated worlds, with one material per triangle.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace hylivo::sim {

/// Surface appearance: a procedural albedo with natural-image statistics
/// (see texture.hpp) and the LiDAR reflectivity.
struct Material {
  Eigen::Vector3f albedo = Eigen::Vector3f::Constant(0.5F);  ///< mean linear RGB albedo
  float contrast = 0.5F;      ///< relative amplitude of the multi-scale noise
  float scale_m = 2.0F;       ///< coarsest texture scale
  float stains = 0.3F;        ///< strength of dark blob-like stains
  float reflectivity = 0.5F;  ///< LiDAR reflectivity (0..1)
};

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<std::uint16_t> material;  ///< per triangle
  std::vector<Material> materials;

  std::uint16_t add_material(const Material& m);
  void add_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                    std::uint16_t mat);
  /// Quad a-b-c-d (counter-clockwise seen from the front).
  void add_quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                const Eigen::Vector3f& d, std::uint16_t mat);
  /// Axis-aligned box (6 faces), e.g. pillars, crates, furniture.
  void add_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, std::uint16_t mat);
  /// Height field z = h(x, y) on [x0, x1] x [y0, y1] with grid step `step`.
  void add_height_field(float x0, float x1, float y0, float y1, float step,
                        const std::function<float(float, float)>& h, std::uint16_t mat);
  /// Generalised tube: rings[i] are closed polygons (same vertex count) joined in order.
  void add_tube(const std::vector<std::vector<Eigen::Vector3f>>& rings, std::uint16_t mat);
  /// Vertical cylinder (prism with `sides` faces) from z0 to z1.
  void add_cylinder(const Eigen::Vector2f& center, float radius, float z0, float z1, int sides,
                    std::uint16_t mat);
};

}  // namespace hylivo::sim
