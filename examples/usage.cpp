// The README's usage example, built and run by the tests so that it stays true.
#include <comap/comap.hpp>
#include <comap/io/map_csv.hpp>
#include <iostream>

int main() {
  comap::SharedMap<double> map;
  if (!map.addKnownLandmark(68, {1.11, 2.40}) || !map.addKnownLandmark(119, {1.60, 1.89})) return 1;

  // Naomark 107 (0.155 m) seen 0.10 rad wide, 0.45 rad left, 0.25 rad below the axis of a camera 0.5 m up.
  const auto T_robot_camera = comap::transformFromPosition6D(0.05, 0.0, 0.50, 0.0, 0.0, 0.0);
  const auto mark = comap::observeNaomark<double>({107, 0.45, 0.25, 0.10, 0.10, 0.0, T_robot_camera}, 0.155);
  if (!mark) return 1;
  // Known marks as bluenao sees them (x forward, y left, metres), 5 cm standard deviation.
  using Obs = comap::Observation<double>;
  if (!map.addRobot("bluenao", {Obs::fromPoint(68, {1.80, -0.36}, 0.05), Obs::fromPoint(119, {1.29, -0.85}, 0.05), *mark}))
    return 1;
  map.solve();
  const auto pose = map.robotPose("bluenao");
  if (!pose) return std::cerr << comap::toString(pose.error()) << '\n', 1;
  std::cout << "bluenao at (" << pose->T_map_robot.x << ", " << pose->T_map_robot.y << "), heading "
            << pose->T_map_robot.heading << " rad, sigma_x " << std::sqrt(pose->cov_pose(0, 0)) << " m\n";
  comap::io::writeMapCsv(map, std::cout);
}
