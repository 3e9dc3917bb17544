// A camera image read as 8-bit grey, for the tag detector: binary PNM (P5 grey, P6 colour) by
// libapriltag's reader after a strict check of the header it can read, JPEG by libjpeg-turbo's
// TurboJPEG (Debian libturbojpeg0-dev), PNG by libpng's simplified API (libpng-dev). Colour
// becomes grey. Every decoder's error is a message: nothing printed, nothing aborted, and an
// image of another size than the camera's is refused before its pixels are decoded.
#pragma once

#include <apriltag/common/image_u8.h>
#include <png.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

namespace tools {

struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major, width bytes per row
};

/// A grey image, or why there is none ("" when there is).
struct ImageRead {
  GrayImage image;
  std::string error;
};

namespace detail {

inline std::string sizeMismatch(int width, int height, int expected_width, int expected_height) {
  return std::to_string(width) + "x" + std::to_string(height) + " pixels, but the camera is calibrated for " +
         std::to_string(expected_width) + "x" + std::to_string(expected_height);
}

/// @brief The header of a binary PNM (P5, P6) as libapriltag's reader parses it: line by line
/// ('\n' ends a line), '#' lines skipped, the magic "P5" or "P6" first, then the width, height and
/// maximum value, separated by single spaces or line ends. Anything it would misread (tabs, CR, a
/// comment after a number) is refused here. @return "" and the size, or why not
inline std::string readPnmHeader(const std::string& bytes, int& width, int& height, std::size_t& data_start) {
  long long values[3] = {0, 0, 0};
  int count = 0;
  std::size_t at = 0;
  bool magic = false;
  while (count < 3) {
    const std::size_t end = bytes.find('\n', at);
    if (end == std::string::npos) return "a PNM header without its width, height and maximum value on lines ending in '\\n'";
    std::string line = bytes.substr(at, end - at);
    at = end + 1;
    if (!line.empty() && line[0] == '#') continue;
    std::size_t k = 0;
    if (!magic) {
      if (line.size() < 2 || line[0] != 'P' || (line[1] != '5' && line[1] != '6')) return "not a binary PNM";
      magic = true;
      k = 2;
    }
    while (k < line.size() && count < 3) {
      while (k < line.size() && line[k] == ' ') ++k;
      if (k == line.size()) break;
      if (line[k] < '0' || line[k] > '9') return "a PNM header libapriltag cannot read (use spaces and '\\n' between its numbers)";
      long long value = 0;
      for (; k < line.size() && line[k] >= '0' && line[k] <= '9'; ++k) value = value < 100000000 ? 10 * value + (line[k] - '0') : value;
      values[count++] = value;
    }
    if (k < line.size()) return "a PNM header with more on its last line than the maximum value (libapriltag reads the pixels after it)";
  }
  if (values[2] != 255) return "a PNM image with maximum value " + std::to_string(values[2]) + ": libapriltag reads 8-bit images (255)";
  if (values[0] <= 0 || values[1] <= 0 || values[0] > 65535 || values[1] > 65535) return "a PNM image of no or absurd size";
  width = static_cast<int>(values[0]);
  height = static_cast<int>(values[1]);
  data_start = at;
  return "";
}

inline ImageRead readPnm(const std::string& file, const std::string& bytes, int expected_width, int expected_height) {
  ImageRead read;
  int width = 0, height = 0;
  std::size_t data_start = 0;
  if (std::string why = readPnmHeader(bytes, width, height, data_start); !why.empty()) return {{}, why};
  if (width != expected_width || height != expected_height) return {{}, sizeMismatch(width, height, expected_width, expected_height)};
  const std::size_t needed = std::size_t(width) * std::size_t(height) * (bytes[1] == '6' ? 3 : 1);
  if (bytes.size() - data_start < needed) {
    return {{}, "truncated: " + std::to_string(width) + "x" + std::to_string(height) + " pixels need " + std::to_string(needed) +
                    " bytes, the file has " + std::to_string(bytes.size() - data_start)};
  }
  const std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> image(image_u8_create_from_pnm(file.c_str()), image_u8_destroy);
  if (!image || image->width != width || image->height != height) return {{}, "libapriltag could not read this PNM"};
  read.image.width = width;
  read.image.height = height;
  read.image.pixels.resize(std::size_t(width) * std::size_t(height));
  for (int v = 0; v < height; ++v) {
    std::copy_n(image->buf + std::size_t(v) * std::size_t(image->stride), std::size_t(width),
                read.image.pixels.begin() + std::ptrdiff_t(v) * width);
  }
  return read;
}

inline ImageRead readJpeg(const std::string& bytes, int expected_width, int expected_height) {
  const std::unique_ptr<void, int (*)(tjhandle)> handle(tjInitDecompress(), tjDestroy);
  if (!handle) return {{}, "cannot start the JPEG decoder"};
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  int width = 0, height = 0, subsampling = 0, colour_space = 0;
  if (tjDecompressHeader3(handle.get(), data, static_cast<unsigned long>(bytes.size()), &width, &height, &subsampling, &colour_space) != 0) {
    return {{}, std::string("not a JPEG libjpeg-turbo reads: ") + tjGetErrorStr2(handle.get())};
  }
  if (width != expected_width || height != expected_height) return {{}, sizeMismatch(width, height, expected_width, expected_height)};
  ImageRead read;
  read.image.width = width;
  read.image.height = height;
  read.image.pixels.resize(std::size_t(width) * std::size_t(height));
  // A warning (corrupt or truncated data, filled in by the decoder) is an error here.
  if (tjDecompress2(handle.get(), data, static_cast<unsigned long>(bytes.size()), read.image.pixels.data(), width, width, height, TJPF_GRAY,
                    TJFLAG_STOPONWARNING | TJFLAG_ACCURATEDCT) != 0) {
    return {{}, std::string("a damaged JPEG: ") + tjGetErrorStr2(handle.get())};
  }
  return read;
}

inline ImageRead readPng(const std::string& bytes, int expected_width, int expected_height) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) return {{}, std::string("not a PNG libpng reads: ") + png.message};
  if (int(png.width) != expected_width || int(png.height) != expected_height) {
    png_image_free(&png);
    return {{}, sizeMismatch(int(png.width), int(png.height), expected_width, expected_height)};
  }
  png.format = PNG_FORMAT_GRAY;
  ImageRead read;
  read.image.width = int(png.width);
  read.image.height = int(png.height);
  read.image.pixels.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, read.image.pixels.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    return {{}, "a damaged PNG: " + message};
  }
  return read;
}

}  // namespace detail

/// @brief The image in @p file as 8-bit grey, by its first bytes: binary PNM, JPEG or PNG.
/// @return the image, or why not (without the file's name): unreadable, another format, another
/// size than @p expected_width x @p expected_height, truncated or damaged
inline ImageRead readGrayImage(const std::string& file, int expected_width, int expected_height) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {{}, "cannot open file for reading"};
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return {{}, "read error"};
  const auto byte = [&](std::size_t k) { return k < bytes.size() ? static_cast<unsigned char>(bytes[k]) : 0u; };
  if (byte(0) == 'P' && (byte(1) == '5' || byte(1) == '6')) return detail::readPnm(file, bytes, expected_width, expected_height);
  if (byte(0) == 'P' && byte(1) >= '1' && byte(1) <= '4') {
    return {{}, "a plain-text or 1-bit PNM (P" + std::string(1, static_cast<char>(byte(1))) +
                    "): libapriltag reads binary P5 (grey) and P6 (colour)"};
  }
  if (byte(0) == 0xFF && byte(1) == 0xD8) return detail::readJpeg(bytes, expected_width, expected_height);
  if (byte(0) == 0x89 && byte(1) == 'P' && byte(2) == 'N' && byte(3) == 'G') return detail::readPng(bytes, expected_width, expected_height);
  return {{}, "not a PNM, JPEG or PNG image"};
}

}  // namespace tools
