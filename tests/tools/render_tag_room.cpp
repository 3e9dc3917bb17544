// comap-render-tag-room DIR: the study's room with AprilTags (support/tag_room.hpp) as comap-tags
// reads it: the camera's camera_info YAML, the known tags' CSV and each robot's pictures (8-bit
// PGM), with the truth beside them (truth.csv: Type,ID,X,Y,Orientation, as the map CSV). The
// images are rendered with libapriltag's tag36h11 codes, blurred and noisy, from a fixed seed.
// Prints the comap-tags arguments that map them, run in DIR. DIR/formats holds orangenao's first
// picture as JPEG, PNG and colour PPM, and cut short (for comap-tags' readers' tests). DIR is
// made if missing; exit 2 when it cannot be written.
#include "support/tag_room.hpp"

#include <apriltag/common/image_u8.h>
#include <apriltag/tag36h11.h>
#include <png.h>
#include <turbojpeg.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <system_error>
#include <cstdint>
#include <memory>
#include <random>
#include <string>

namespace {

bool writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return static_cast<bool>(out.flush());
}

/// @p image as orangenao_0.jpg (quality 95), .png, _colour.ppm (grey in all 3 channels), and
/// truncated_.jpg, truncated_.png (their first 60 %).
bool writeFormats(const std::string& dir, const comap::test::GrayImage& image) {
  std::error_code made;
  std::filesystem::create_directories(dir, made);
  const std::unique_ptr<void, int (*)(tjhandle)> encoder(tjInitCompress(), tjDestroy);
  unsigned char* jpeg = nullptr;
  unsigned long jpeg_size = 0;
  if (!encoder || tjCompress2(encoder.get(), image.pixels.data(), image.width, image.width, image.height, TJPF_GRAY, &jpeg, &jpeg_size,
                              TJSAMP_GRAY, 95, TJFLAG_ACCURATEDCT) != 0) {
    return false;
  }
  const std::string jpeg_bytes(reinterpret_cast<const char*>(jpeg), jpeg_size);
  tjFree(jpeg);
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_GRAY;
  png_alloc_size_t png_size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &png_size, 0, image.pixels.data(), 0, nullptr)) return false;
  std::string png_bytes(png_size, '\0');
  if (!png_image_write_to_memory(&png, &png_bytes[0], &png_size, 0, image.pixels.data(), 0, nullptr)) return false;
  png_bytes.resize(png_size);
  std::string ppm = "P6\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  for (const std::uint8_t level : image.pixels) ppm.append(3, static_cast<char>(level));
  return writeText(dir + "/orangenao_0.jpg", jpeg_bytes) && writeText(dir + "/orangenao_0.png", png_bytes) &&
         writeText(dir + "/orangenao_0_colour.ppm", ppm) && writeText(dir + "/truncated.jpg", jpeg_bytes.substr(0, jpeg_bytes.size() * 6 / 10)) &&
         writeText(dir + "/truncated.png", png_bytes.substr(0, png_bytes.size() * 6 / 10));
}

std::string fixed(double value, int digits = 4) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: comap-render-tag-room DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::error_code made;
  std::filesystem::create_directories(dir, made);
  const comap::test::TagRoom room = comap::test::studyTagRoom();
  const std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> family(tag36h11_create(), tag36h11_destroy);
  const auto& c = room.camera;
  const std::string camera_info = "image_width: 640\nimage_height: 480\ncamera_name: rendered\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" +
                                  fixed(c.fx, 1) + ", 0, " + fixed(c.cx, 1) + ", 0, " + fixed(c.fy, 1) + ", " + fixed(c.cy, 1) +
                                  ", 0, 0, 1]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
                                  "  data: [0, 0, 0, 0, 0]\n";
  std::string known = "id,x,y,yaw\n", truth = "Type,ID,X,Y,Orientation\n";
  for (const auto& tag : room.tags) {
    const std::string row = std::to_string(tag.id) + "," + fixed(tag.p_map.x()) + "," + fixed(tag.p_map.y()) + "," + fixed(tag.yaw_map);
    if (tag.known) known += row + "\n";
    truth += std::string(tag.known ? "KnownLandmark," : "UnknownLandmark,") + row + "\n";
  }
  for (const auto& [name, pose] : room.robots) {
    truth += "Robot," + name + "," + fixed(pose.x) + "," + fixed(pose.y) + "," + fixed(pose.heading) + "\n";
  }
  if (!writeText(dir + "/camera.yaml", camera_info) || !writeText(dir + "/known_tags.csv", known) ||
      !writeText(dir + "/truth.csv", truth)) {
    std::fprintf(stderr, "comap-render-tag-room: cannot write into %s\n", dir.c_str());
    return 2;
  }
  std::mt19937 rng(2017);
  std::string arguments = "--camera camera.yaml --size " + fixed(room.tag_size, 2) + " --mount 0,0," + fixed(room.camera_height, 2) +
                          " --known known_tags.csv";
  std::map<std::string, int> taken;  // pictures per robot so far
  for (const auto& view : room.views) {
    comap::test::GrayImage image = comap::test::renderView(room, view, family.get(), rng);
    const std::string file = view.robot + "_" + std::to_string(taken[view.robot]++) + ".pgm";
    image_u8_t wrapped{image.width, image.height, image.width, image.pixels.data()};
    std::string path = dir;
    path.append("/").append(file);
    if (image_u8_write_pnm(&wrapped, path.c_str()) != 0) {
      std::fprintf(stderr, "comap-render-tag-room: cannot write %s/%s\n", dir.c_str(), file.c_str());
      return 2;
    }
    arguments += " --robot " + view.robot + "=" + file + (view.pan == 0.0 ? "" : "@" + fixed(view.pan, 2));
    if (file == "orangenao_0.pgm" && !writeFormats(dir + "/formats", image)) {
      std::fprintf(stderr, "comap-render-tag-room: cannot write %s/formats\n", dir.c_str());
      return 2;
    }
  }
  std::printf("%s\n", arguments.c_str());
  return 0;
}
