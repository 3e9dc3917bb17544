# The image readers of comap-tags and comap-render-tag-room (examples/camera_image.hpp): libpng
# (Debian libpng-dev, CMake's FindPNG: PNG::PNG) and libjpeg-turbo's TurboJPEG API (Debian
# libturbojpeg0-dev, which installs no CMake package: comap::turbojpeg). Only with
# COMAP_WITH_APRILTAG; the library never needs them.
find_package(PNG REQUIRED)
if(NOT TARGET comap::turbojpeg)
  find_path(COMAP_TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
  find_library(COMAP_TURBOJPEG_LIBRARY turbojpeg REQUIRED)
  add_library(comap::turbojpeg UNKNOWN IMPORTED GLOBAL)
  set_target_properties(comap::turbojpeg PROPERTIES IMPORTED_LOCATION "${COMAP_TURBOJPEG_LIBRARY}"
                                                    INTERFACE_INCLUDE_DIRECTORIES "${COMAP_TURBOJPEG_INCLUDE_DIR}")
endif()
