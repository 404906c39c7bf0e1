#include "evaluation/raster.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#ifdef NOOK_EVALUATION_HAVE_ZLIB
#include <zlib.h>
#endif

namespace nook::evaluation {

OrthoView FitOrthoView(const Mesh& mesh, const std::vector<Eigen::Vector3d>& extra_points, const Eigen::Vector3d& direction,
                       const Eigen::Vector3d& up, int max_size_px, const std::vector<uint8_t>& framed_triangles) {
  OrthoView view;
  view.direction = direction.normalized();
  view.up = up.normalized();
  view.right = view.direction.cross(view.up).normalized();
  double r_lo = std::numeric_limits<double>::infinity(), r_hi = -r_lo, u_lo = r_lo, u_hi = -r_lo;
  auto include = [&](const Eigen::Vector3d& p) {
    r_lo = std::min(r_lo, p.dot(view.right));
    r_hi = std::max(r_hi, p.dot(view.right));
    u_lo = std::min(u_lo, p.dot(view.up));
    u_hi = std::max(u_hi, p.dot(view.up));
  };
  const bool framed = framed_triangles.size() == static_cast<size_t>(mesh.NumTriangles()) &&
                      std::find(framed_triangles.begin(), framed_triangles.end(), 1) != framed_triangles.end();
  if (framed) {
    for (int t = 0; t < mesh.NumTriangles(); ++t) {
      if (!framed_triangles[t]) continue;
      for (int k = 0; k < 3; ++k) include(mesh.Vertex(mesh.triangles[t][k]));
    }
  } else {
    for (int i = 0; i < mesh.NumVertices(); ++i) include(mesh.Vertex(i));
  }
  for (const Eigen::Vector3d& p : extra_points) include(p);
  if (!(r_hi >= r_lo)) r_lo = r_hi = u_lo = u_hi = 0;
  const double extent = std::max({r_hi - r_lo, u_hi - u_lo, 1e-6});
  view.margin = 8;
  view.scale = (max_size_px - 2 * view.margin) / extent;
  view.right_min = r_lo;
  view.up_max = u_hi;
  view.width = static_cast<int>(std::ceil((r_hi - r_lo) * view.scale + 2 * view.margin));
  view.height = static_cast<int>(std::ceil((u_hi - u_lo) * view.scale + 2 * view.margin));
  return view;
}

RgbImage RenderOrtho(const Mesh& mesh, const std::vector<std::array<uint8_t, 3>>& face_rgb, const OrthoView& view) {
  RgbImage image;
  image.width = std::max(1, view.width);
  image.height = std::max(1, view.height);
  image.rgb.assign(static_cast<size_t>(image.width) * image.height * 3, 255);
  std::vector<double> depth(static_cast<size_t>(image.width) * image.height, std::numeric_limits<double>::infinity());
  auto shade = [&](int t, int x, int y, double z) {
    if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
    const size_t i = static_cast<size_t>(y) * image.width + x;
    if (z >= depth[i]) return;
    depth[i] = z;
    const double light = 0.55 + 0.45 * std::abs(mesh.FaceNormal(t).dot(view.direction));
    for (int c = 0; c < 3; ++c) image.rgb[3 * i + c] = static_cast<uint8_t>(std::lround(face_rgb[t][c] * light));
  };
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    Eigen::Vector3d corner[3];
    mesh.TriangleCorners(t, &corner[0], &corner[1], &corner[2]);
    Eigen::Vector2d p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = view.Pixel(corner[k]);
      z[k] = corner[k].dot(view.direction);
    }
    const double x_lo = std::min({p[0].x(), p[1].x(), p[2].x()}), x_hi = std::max({p[0].x(), p[1].x(), p[2].x()});
    const double y_lo = std::min({p[0].y(), p[1].y(), p[2].y()}), y_hi = std::max({p[0].y(), p[1].y(), p[2].y()});
    // Outside the picture (a framed view of part of a city model): nothing to draw, and no cast of
    // a far coordinate to int.
    if (!(x_hi >= 0 && y_hi >= 0 && x_lo < image.width && y_lo < image.height)) continue;
    const double area = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (x_hi - x_lo < 1 && y_hi - y_lo < 1) {  // sub-pixel: one splat
      const Eigen::Vector2d c = (p[0] + p[1] + p[2]) / 3.0;
      shade(t, static_cast<int>(c.x()), static_cast<int>(c.y()), (z[0] + z[1] + z[2]) / 3.0);
      continue;
    }
    if (std::abs(area) < 1e-12) continue;  // seen edge-on
    for (int y = std::max(0, static_cast<int>(y_lo)); y <= std::min(image.height - 1, static_cast<int>(y_hi)); ++y) {
      for (int x = std::max(0, static_cast<int>(x_lo)); x <= std::min(image.width - 1, static_cast<int>(x_hi)); ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        double w[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d& a = p[(k + 1) % 3];
          const Eigen::Vector2d& b = p[(k + 2) % 3];
          w[k] = ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x()) / area;
        }
        if (w[0] < 0 || w[1] < 0 || w[2] < 0) continue;
        shade(t, x, y, w[0] * z[0] + w[1] * z[1] + w[2] * z[2]);
      }
    }
  }
  return image;
}

namespace {

uint32_t Crc32(const std::string& data, size_t begin) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = begin; i < data.size(); ++i) c = table[(c ^ static_cast<uint8_t>(data[i])) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void PutBigEndian(std::string* out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out->push_back(static_cast<char>((v >> shift) & 0xFF));
}

void Chunk(std::string* png, const char* type, const std::string& data) {
  PutBigEndian(png, static_cast<uint32_t>(data.size()));
  const size_t start = png->size();
  png->append(type, 4);
  png->append(data);
  PutBigEndian(png, Crc32(*png, start));
}

std::string Deflate(const std::string& raw) {
#ifdef NOOK_EVALUATION_HAVE_ZLIB
  uLongf size = compressBound(raw.size());
  std::string compressed(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(compressed.data()), &size, reinterpret_cast<const Bytef*>(raw.data()), raw.size(), 6) == Z_OK) {
    compressed.resize(size);
    return compressed;
  }
#endif
  // zlib stream of stored blocks (no compression) with its Adler-32.
  std::string out = "\x78\x01";
  for (size_t begin = 0; begin < raw.size() || begin == 0; begin += 65535) {
    const size_t length = std::min<size_t>(65535, raw.size() - begin);
    out.push_back(begin + length >= raw.size() ? 1 : 0);
    out.push_back(static_cast<char>(length & 0xFF));
    out.push_back(static_cast<char>(length >> 8));
    out.push_back(static_cast<char>(~length & 0xFF));
    out.push_back(static_cast<char>((~length >> 8) & 0xFF));
    out.append(raw, begin, length);
    if (raw.empty()) break;
  }
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  PutBigEndian(&out, (b << 16) | a);
  return out;
}

}  // namespace

std::string EncodePng(const RgbImage& image) {
  std::string raw;
  raw.reserve(static_cast<size_t>(image.height) * (1 + 3 * image.width));
  for (int y = 0; y < image.height; ++y) {
    raw.push_back(0);  // filter: none
    raw.append(reinterpret_cast<const char*>(image.rgb.data()) + static_cast<size_t>(y) * 3 * image.width, 3 * image.width);
  }
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string header;
  PutBigEndian(&header, image.width);
  PutBigEndian(&header, image.height);
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, deflate, no filter set, no interlace
  Chunk(&png, "IHDR", header);
  Chunk(&png, "IDAT", Deflate(raw));
  Chunk(&png, "IEND", "");
  return png;
}

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 2]);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? kAlphabet[v & 63] : '=');
  }
  return out;
}

}  // namespace nook::evaluation
