#include <cmath>

#include <hylivo/common/error.hpp>
#include <hylivo/sim/mesh.hpp>

namespace hylivo::sim {

std::uint16_t Mesh::add_material(const Material& m) {
  materials.push_back(m);
  return static_cast<std::uint16_t>(materials.size() - 1);
}

void Mesh::add_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                        std::uint16_t mat) {
  const int base = static_cast<int>(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  triangles.emplace_back(base, base + 1, base + 2);
  material.push_back(mat);
}

void Mesh::add_quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                    const Eigen::Vector3f& d, std::uint16_t mat) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), {a, b, c, d});
  triangles.emplace_back(base, base + 1, base + 2);
  triangles.emplace_back(base, base + 2, base + 3);
  material.insert(material.end(), {mat, mat});
}

void Mesh::add_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, std::uint16_t mat) {
  auto v = [&](int i) {
    return Eigen::Vector3f((i & 1) != 0 ? hi.x() : lo.x(), (i & 2) != 0 ? hi.y() : lo.y(),
                           (i & 4) != 0 ? hi.z() : lo.z());
  };
  add_quad(v(0), v(2), v(3), v(1), mat);  // bottom
  add_quad(v(4), v(5), v(7), v(6), mat);  // top
  add_quad(v(0), v(1), v(5), v(4), mat);  // y = lo
  add_quad(v(2), v(6), v(7), v(3), mat);  // y = hi
  add_quad(v(0), v(4), v(6), v(2), mat);  // x = lo
  add_quad(v(1), v(3), v(7), v(5), mat);  // x = hi
}

void Mesh::add_height_field(float x0, float x1, float y0, float y1, float step,
                            const std::function<float(float, float)>& h, std::uint16_t mat) {
  const int nx = static_cast<int>(std::ceil((x1 - x0) / step)) + 1;
  const int ny = static_cast<int>(std::ceil((y1 - y0) / step)) + 1;
  const int base = static_cast<int>(vertices.size());
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const float x = x0 + static_cast<float>(i) * step;
      const float y = y0 + static_cast<float>(j) * step;
      vertices.emplace_back(x, y, h(x, y));
    }
  }
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = base + j * nx + i;
      triangles.emplace_back(a, a + 1, a + nx + 1);
      triangles.emplace_back(a, a + nx + 1, a + nx);
      material.insert(material.end(), {mat, mat});
    }
  }
}

void Mesh::add_tube(const std::vector<std::vector<Eigen::Vector3f>>& rings, std::uint16_t mat) {
  if (rings.size() < 2) fail(ErrorCode::kInternal, "sim: a tube needs at least two rings");
  const int n = static_cast<int>(rings.front().size());
  const int base = static_cast<int>(vertices.size());
  for (const auto& ring : rings) {
    if (static_cast<int>(ring.size()) != n) fail(ErrorCode::kInternal, "sim: tube rings differ in size");
    vertices.insert(vertices.end(), ring.begin(), ring.end());
  }
  for (int r = 0; r + 1 < static_cast<int>(rings.size()); ++r) {
    for (int k = 0; k < n; ++k) {
      const int a = base + r * n + k;
      const int b = base + r * n + (k + 1) % n;
      triangles.emplace_back(a, b, b + n);
      triangles.emplace_back(a, b + n, a + n);
      material.insert(material.end(), {mat, mat});
    }
  }
}

void Mesh::add_cylinder(const Eigen::Vector2f& center, float radius, float z0, float z1, int sides,
                        std::uint16_t mat) {
  for (int k = 0; k < sides; ++k) {
    const float a0 = 6.2831853F * static_cast<float>(k) / static_cast<float>(sides);
    const float a1 = 6.2831853F * static_cast<float>(k + 1) / static_cast<float>(sides);
    const Eigen::Vector2f p0 = center + radius * Eigen::Vector2f(std::cos(a0), std::sin(a0));
    const Eigen::Vector2f p1 = center + radius * Eigen::Vector2f(std::cos(a1), std::sin(a1));
    add_quad({p0.x(), p0.y(), z0}, {p1.x(), p1.y(), z0}, {p1.x(), p1.y(), z1}, {p0.x(), p0.y(), z1}, mat);
  }
}

}  // namespace hylivo::sim
