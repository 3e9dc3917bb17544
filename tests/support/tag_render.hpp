// Renders grayscale camera images of AprilTags for the detector tests: each pixel of the tag's
// neighbourhood is the mean of supersample x supersample rays through the (distorted) camera,
// each ray intersected with the tag's plane and read from the tag's own image
// (apriltag_to_image: libapriltag's codes and bit layout), then a Gaussian blur and pixel noise.
#pragma once

#include <comap/adapters/tag_pose.hpp>

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace comap::test {

/// A grayscale image, row-major.
struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};

struct TagRenderOptions {
  int width = 640, height = 480;
  double background = 150.0;  ///< the wall's grey level
  double blur_sigma = 0.8;    ///< [px], Gaussian
  double noise_sigma = 2.0;   ///< grey levels, Gaussian per pixel
  int supersample = 4;        ///< rays per pixel side
};

/// A tag of family @p family (its @p index-th code) placed by @p T_camera_tag (tag frame: x to the
/// right and y up as seen from the front, z its outward normal, towards the viewer), @p tag_size
/// the side of its black border [m] (libapriltag's tag size).
struct PlacedTag {
  apriltag_family_t* family = nullptr;
  int index = 0;
  Eigen::Isometry3d T_camera_tag = Eigen::Isometry3d::Identity();
  double tag_size = 0.16;
};

/// The index of pixel (@p u, @p v) in a row-major image @p width wide.
inline std::size_t pixelIndex(int u, int v, int width) {
  return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
}

/// The image @p camera takes of @p tags on a plain wall, with noise from @p rng.
inline GrayImage renderTags(const comap::PinholeCamera& camera, const std::vector<PlacedTag>& tags, const TagRenderOptions& options,
                            std::mt19937& rng) {
  GrayImage image;
  image.width = options.width;
  image.height = options.height;
  std::vector<double> value(static_cast<std::size_t>(options.width) * static_cast<std::size_t>(options.height), options.background);
  int box_u0 = options.width, box_v0 = options.height, box_u1 = -1, box_v1 = -1;  // what differs from the wall
  for (const PlacedTag& tag : tags) {
    const std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> texture(apriltag_to_image(tag.family, tag.index), image_u8_destroy);
    const int cells = tag.family->total_width;                            // the texture's side, white border included
    const double cell = tag.tag_size / double(tag.family->width_at_border);  // [m]
    const double half = 0.5 * cells * cell;
    const Eigen::Matrix3d r = tag.T_camera_tag.linear();
    const Eigen::Vector3d t = tag.T_camera_tag.translation();
    // The pixels the texture covers, and a margin.
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (const double a : {-half, half}) {
      for (const double b : {-half, half}) {
        const Eigen::Vector3d p = r * Eigen::Vector3d(a, b, 0.0) + t;
        const Eigen::Vector2d pixel = camera.project(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
        u0 = std::min(u0, pixel.x()), u1 = std::max(u1, pixel.x()), v0 = std::min(v0, pixel.y()), v1 = std::max(v1, pixel.y());
      }
    }
    const int first_u = std::max(0, int(std::floor(u0)) - 3), last_u = std::min(options.width - 1, int(std::ceil(u1)) + 3);
    const int first_v = std::max(0, int(std::floor(v0)) - 3), last_v = std::min(options.height - 1, int(std::ceil(v1)) + 3);
    // The plane's homography [r1 r2 t] (a, b, 1) ~ (x, y, 1), inverted once: a ray to (a, b).
    Eigen::Matrix3d plane;
    plane << r.col(0), r.col(1), t;
    const Eigen::Matrix3d to_plane = plane.inverse();
    box_u0 = std::min(box_u0, first_u), box_v0 = std::min(box_v0, first_v);
    box_u1 = std::max(box_u1, last_u), box_v1 = std::max(box_v1, last_v);
    const int n = options.supersample;
    const bool distorted = std::any_of(camera.distortion.begin(), camera.distortion.end(), [](double k) { return k != 0.0; });
    for (int v = first_v; v <= last_v; ++v) {
      for (int u = first_u; u <= last_u; ++u) {
        double sum = 0.0;
        for (int sv = 0; sv < n; ++sv) {
          for (int su = 0; su < n; ++su) {
            // pixel centres at integer coordinates, as libapriltag's corners are
            const double pu = u - 0.5 + (su + 0.5) / n, pv = v - 0.5 + (sv + 0.5) / n;
            double x = (pu - camera.cx) / camera.fx, y = (pv - camera.cy) / camera.fy;  // without distortion
            bool ray = true;
            if (distorted) {
              const auto undistorted = camera.undistort(Eigen::Vector2d(pu, pv));
              ray = undistorted.has_value();
              if (ray) x = undistorted->x(), y = undistorted->y();
            }
            double sample = options.background;
            if (ray) {
              const double w = to_plane(2, 0) * x + to_plane(2, 1) * y + to_plane(2, 2);  // 1 / depth along the ray, > 0 in front
              const double a = (to_plane(0, 0) * x + to_plane(0, 1) * y + to_plane(0, 2)) / w;
              const double b = (to_plane(1, 0) * x + to_plane(1, 1) * y + to_plane(1, 2)) / w;
              const int col = int(std::floor(a / cell + 0.5 * cells));
              const int row = int(std::floor(0.5 * cells - b / cell));  // row 0 at the top (y up)
              if (w > 0.0 && col >= 0 && col < cells && row >= 0 && row < cells) {
                sample = texture->buf[row * texture->stride + col];
              }
            }
            sum += sample;
          }
        }
        value[pixelIndex(u, v, options.width)] = sum / (n * n);
      }
    }
  }
  // Separable Gaussian blur (where the image is not the plain wall), then noise.
  const int radius = std::max(1, int(std::ceil(3.0 * options.blur_sigma)));
  std::vector<double> kernel(2 * static_cast<std::size_t>(radius) + 1);  // tap i at offset i - radius
  double total = 0.0;
  for (std::size_t i = 0; i < kernel.size(); ++i) {
    const double offset = double(i) - double(radius);
    total += kernel[i] = std::exp(-0.5 * offset * offset / (options.blur_sigma * options.blur_sigma));
  }
  for (double& k : kernel) k /= total;
  std::vector<double> pass(value), blurred(value);
  const auto at = [&](const std::vector<double>& source, int u, int v) {
    return source[pixelIndex(std::clamp(u, 0, options.width - 1), std::clamp(v, 0, options.height - 1), options.width)];
  };
  const int blur_u0 = std::max(0, box_u0 - radius), blur_u1 = std::min(options.width - 1, box_u1 + radius);
  const int blur_v0 = std::max(0, box_v0 - radius), blur_v1 = std::min(options.height - 1, box_v1 + radius);
  for (int v = blur_v0; v <= blur_v1; ++v) {
    for (int u = blur_u0; u <= blur_u1; ++u) {
      double s = 0.0;
      for (std::size_t i = 0; i < kernel.size(); ++i) s += kernel[i] * at(value, u + int(i) - radius, v);
      pass[pixelIndex(u, v, options.width)] = s;
    }
  }
  for (int v = blur_v0; v <= blur_v1; ++v) {
    for (int u = blur_u0; u <= blur_u1; ++u) {
      double s = 0.0;
      for (std::size_t i = 0; i < kernel.size(); ++i) s += kernel[i] * at(pass, u, v + int(i) - radius);
      blurred[pixelIndex(u, v, options.width)] = s;
    }
  }
  // Pixel noise: 4096 Gaussian draws from @p rng, picked for each pixel by a xorshift seeded from
  // it (a draw per pixel was most of a sanitized test's time).
  std::normal_distribution<double> noise(0.0, options.noise_sigma);
  std::vector<double> draws(4096);
  for (double& draw : draws) draw = noise(rng);
  std::uint32_t state = static_cast<std::uint32_t>(rng()) | 1u;
  image.pixels.resize(value.size());
  for (std::size_t k = 0; k < blurred.size(); ++k) {
    state ^= state << 13, state ^= state >> 17, state ^= state << 5;
    const double level = blurred[k] + draws[state & 4095u];
    image.pixels[k] = static_cast<std::uint8_t>(level <= 0.0 ? 0.0 : level >= 255.0 ? 255.0 : level + 0.5);
  }
  return image;
}

/// The pose of a vertical tag whose centre is at @p centre and outward normal has yaw @p yaw,
/// both in the robot frame (x forward, y left, z up): x to its right as seen from the front, y up.
inline Eigen::Isometry3d robotTagPose(const Eigen::Vector3d& centre, double yaw) {
  const Eigen::Vector3d normal(std::cos(yaw), std::sin(yaw), 0.0), up = Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << (-normal).cross(up), up, normal;
  pose.translation() = centre;
  return pose;
}

/// A forward-looking camera @p height above the robot's origin (TagObservationOptions's default mounting, raised).
inline Eigen::Isometry3d forwardCamera(double height) { return comap::TagObservationOptions::forwardLookingCamera(height); }

}  // namespace comap::test
