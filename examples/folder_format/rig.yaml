# A rig in the lvba folder format (see README, "Folder format"). Camera model names and parameter
# order are COLMAP's; this is a 640x480 pinhole camera looking along the LiDAR's +x axis.
camera:
  model: PINHOLE
  width: 640
  height: 480
  params: [480, 480, 320, 240]
# x_lidar = lidar_from_cam * x_cam (row-major 4x4): camera z forward = LiDAR x, camera x right =
# LiDAR -y, camera y down = LiDAR -z; camera 12 cm ahead of and 10 cm below the LiDAR.
lidar_from_cam:
  - [0, 0, 1, 0.12]
  - [-1, 0, 0, 0]
  - [0, -1, 0, -0.10]
  - [0, 0, 0, 1]
# t_cam = t_lidar + time_offset (seconds).
time_offset: 0.0
